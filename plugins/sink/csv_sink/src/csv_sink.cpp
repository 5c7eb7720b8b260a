// csv_sink: records any standard message type, one row per sample, to a CSV file.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <rsoi/msg/text.hpp>
#include <rsoi/rsoi.hpp>

namespace {

using rsoi::CallbackReturn;
using rsoi::StepResult;

class CsvSink final : public rsoi::Component {
 public:
  CsvSink() : in_(DeclareAnyInput("in", {.units = "", .doc = "Samples to record (any standard message type)."})) {}
  ~CsvSink() override { Close(); }

 protected:
  CallbackReturn OnConfigure(const rsoi::Config& config) override {
    every_ = config.Get<int>("every");
    const std::string name = config.Get<std::string>("file", instance_id() + ".csv");
    const rsoi::TypeOps* type = in_.type();
    if (type == nullptr) throw std::runtime_error("input \"in\" is not connected");
    std::vector<std::string> columns;
    if (!rsoi::msg::CsvColumns(*type, columns)) {
      throw std::runtime_error(
          std::string("csv_sink records message types with a field list (RSOI_FIELDS); \"in\" carries ") +
          rsoi::FullTypeName(type->name, type->version) + ", which has none");
    }
    path_ = OutputPath(name);
    file_ = std::fopen(path_.c_str(), "w");
    if (file_ == nullptr) throw std::runtime_error("cannot open " + path_ + ": " + std::strerror(errno));
    std::string header;
    for (const auto& c : columns) header += (header.empty() ? "" : ",") + c;
    header += '\n';
    std::fputs(header.c_str(), file_);
    return CallbackReturn::kSuccess;
  }

  StepResult OnStep() override {
    const rsoi::TypeOps& type = *in_.type();
    while (in_.Read() == rsoi::ReadStatus::kNew) {
      if (count_++ % static_cast<std::uint64_t>(every_) != 0) continue;
      row_.clear();
      (void)rsoi::msg::AppendCsvRow(type, in_.value(), row_);
      row_ += '\n';
      if (std::fwrite(row_.data(), 1, row_.size(), file_) != row_.size()) {
        throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
      }
    }
    return StepResult::kOk;
  }

  CallbackReturn OnDeactivate() override {
    if (file_ != nullptr) std::fflush(file_);
    return CallbackReturn::kSuccess;
  }

  CallbackReturn OnCleanup() override {
    Close();
    return CallbackReturn::kSuccess;
  }

  void OnSafeState() override {
    if (file_ != nullptr) std::fflush(file_);
  }

 private:
  void Close() {
    if (file_ != nullptr) std::fclose(file_);
    file_ = nullptr;
  }

  rsoi::AnyInputPort& in_;
  int every_ = 1;
  std::uint64_t count_ = 0;
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string row_;
};

}  // namespace

RSOI_PLUGIN(CsvSink, "csv_sink", "1.0.0")
