// transparent_3ch: Controller I of Yamamoto (2011) eq. 3.22 (Hashtrudi-Zaad and Salcudean's
// three-channel transparent teleoperator) on the runtime at 1 kHz. The component and the law are
// in libraries/teleoperation; this file names the plugin.
#include "rsoi/teleoperation/controller_component.hpp"

namespace {

class Transparent3ch final : public rsoi::teleoperation::TeleoperationController {
 public:
  Transparent3ch() : TeleoperationController(rsoi::teleoperation::ControllerKind::kI) {}
};

}  // namespace

RSOI_PLUGIN(Transparent3ch, "transparent_3ch", "1.0.0")
