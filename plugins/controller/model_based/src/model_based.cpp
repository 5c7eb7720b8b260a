// model_based: Controller II of Yamamoto (2011) eq. 3.37, teleoperation with an estimated
// environment model, on the runtime at 1 kHz. The component and the law are in
// libraries/teleoperation; this file names the plugin.
#include "rsoi/teleoperation/controller_component.hpp"

namespace {

class ModelBased final : public rsoi::teleoperation::TeleoperationController {
 public:
  ModelBased() : TeleoperationController(rsoi::teleoperation::ControllerKind::kII) {}
};

}  // namespace

RSOI_PLUGIN(ModelBased, "model_based", "1.0.0")
