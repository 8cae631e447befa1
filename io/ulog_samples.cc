#include "io/ulog_samples.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <utility>

#include "common/limits.h"
#include "common/utf8.h"
#include "io/ulog_reader.h"

namespace ironfit {
namespace {

// Gauss to µT: 1 G = 100 µT.
constexpr double kUtPerGauss = 100.0;
constexpr char kSensorMag[] = "sensor_mag";
constexpr char kSensorCombined[] = "sensor_combined";

// One axis of a vector: a field and the element of it.
struct Axis {
  const UlogLayoutField* field = nullptr;
  uint32_t element = 0;
};
using Vector = std::array<Axis, 3>;

// The fields of a topic that the samples table takes.
struct TopicFields {
  Vector field_gauss;
  std::array<std::string, 3> columns;
  const UlogLayoutField* device_id = nullptr;
  std::optional<Vector> accel_m_s2;
  std::optional<Vector> gyro_rad_s;
};

// A number array field of three, as a vector.
std::optional<Vector> ArrayOfThree(const UlogLayout& layout, std::string_view name) {
  const UlogLayoutField* field = layout.Find(name);
  if (field == nullptr || !field->is_array || field->count != 3 || !UlogTypeIsNumber(field->type))
    return std::nullopt;
  return Vector{Axis{field, 0}, Axis{field, 1}, Axis{field, 2}};
}

// The magnetometer fields of a topic (io/ulog_samples.h says which topics have them).
bool FindTopicFields(std::string_view topic, const UlogLayout& layout, TopicFields* fields) {
  if (const std::optional<Vector> vector = ArrayOfThree(layout, "magnetometer_ga")) {
    fields->field_gauss = *vector;
    fields->columns = {"magnetometer_ga[0]", "magnetometer_ga[1]", "magnetometer_ga[2]"};
  } else {
    if (topic.find("mag") == std::string_view::npos) return false;
    static const char* const kAxes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      const UlogLayoutField* axis = layout.Find(kAxes[k]);
      if (axis == nullptr || axis->is_array || !UlogTypeIsNumber(axis->type)) return false;
      fields->field_gauss[k] = Axis{axis, 0};
      fields->columns[k] = kAxes[k];
    }
  }
  const UlogLayoutField* device_id = layout.Find("device_id");
  if (device_id != nullptr && !device_id->is_array && UlogTypeIsUnsigned(device_id->type)) {
    fields->device_id = device_id;
  }
  fields->accel_m_s2 = ArrayOfThree(layout, "accelerometer_m_s2");
  fields->gyro_rad_s = ArrayOfThree(layout, "gyro_rad");
  return true;
}

// Subscribed topics with magnetometer fields and data, in name order.
std::vector<std::string> MagnetometerTopics(const UlogLog& log) {
  std::map<std::string, int64_t> data_of;
  for (const auto& [msg_id, subscription] : log.subscriptions) {
    data_of[subscription.topic] += subscription.data_messages;
  }
  std::vector<std::string> topics;
  for (const auto& [topic, data] : data_of) {
    TopicFields fields;
    if (data > 0 && FindTopicFields(topic, log.layouts.at(topic), &fields)) topics.push_back(topic);
  }
  return topics;
}

std::string Listed(const std::vector<std::string>& topics) {
  std::string shown;
  for (const std::string& topic : topics) shown += (shown.empty() ? "" : ", ") + topic;
  return shown;
}

Status ChooseTopic(const UlogLog& log, const std::string& requested, const std::string& shown,
                   std::string* topic) {
  const std::vector<std::string> topics = MagnetometerTopics(log);
  const auto has = [&](const std::string& name) {
    return std::find(topics.begin(), topics.end(), name) != topics.end();
  };
  const std::string listed = topics.empty() ? "the log has none" : "the log has " + Listed(topics);
  if (!requested.empty()) {
    if (has(requested)) {
      *topic = requested;
      return Status::Ok();
    }
    const bool subscribed = log.layouts.count(requested) != 0;
    return Status::BadInput(
        shown + ": --topic=" + QuoteForMessage(requested) + ": " +
        (subscribed ? "that topic has no magnetometer data" : "the log has no such topic") +
        " (magnetometer topics with data: " + listed + ")");
  }
  for (const char* preferred : {kSensorMag, kSensorCombined}) {
    if (has(preferred)) {
      *topic = preferred;
      return Status::Ok();
    }
  }
  return Status::BadInput(shown + ": no magnetometer samples: the log has no sensor_mag data and " +
                          "no sensor_combined.magnetometer_ga; magnetometer topics with data: " +
                          listed + (topics.empty() ? "" : " (choose one with --topic)"));
}

Eigen::Vector3d ReadVector(std::string_view data, const Vector& vector) {
  Eigen::Vector3d value;
  for (int k = 0; k < 3; ++k) value[k] = ReadUlogNumber(data, *vector[k].field, vector[k].element);
  return value;
}

// Builds the table from the chosen topic's data messages.
class TableBuilder {
 public:
  TableBuilder(const TopicFields& fields, const SamplesCsvOptions& options,
               const std::string& shown, SampleTable* table)
      : fields_(fields), options_(options), shown_(shown), table_(table) {}

  Status Add(const UlogData& message) {
    ++number_;
    const Eigen::Vector3d field_gauss = ReadVector(message.data, fields_.field_gauss);
    if (!(field_gauss.array().abs() * kUtPerGauss <= kMaxFieldUt).all()) {
      const std::string reason = "a field value that is not a number within " +
                                 std::string(kMaxFieldText) + " (" + Shown(field_gauss) + " G)";
      if (options_.bad_rows == BadRows::kStop) {
        return Status::BadInput(shown_ + ": byte " + std::to_string(message.offset) + ": " +
                                message.subscription->topic + " sample " + std::to_string(number_) +
                                ": " + reason);
      }
      if (table_->skipped_rows.size() < kListedSkippedRows) {
        table_->skipped_rows.push_back({number_, reason});
      }
      ++table_->skipped_row_count;
      return Status::Ok();
    }
    if (table_->skipped_row_count > 0 && table_->lines.empty()) {
      for (std::size_t i = 0; i < table_->values.size(); ++i) table_->lines.push_back(i + 1);
    }
    if (table_->skipped_row_count > 0) table_->lines.push_back(number_);
    table_->values.push_back(field_gauss);
    table_->imu.push_back(ImuOf(message));
    if (fields_.accel_m_s2) table_->accel.push_back(ReadVector(message.data, *fields_.accel_m_s2));
    if (fields_.gyro_rad_s) table_->gyro.push_back(ReadVector(message.data, *fields_.gyro_rad_s));
    return Status::Ok();
  }

 private:
  static std::string Shown(const Eigen::Vector3d& value) {
    char text[96];
    std::snprintf(text, sizeof(text), "%g, %g, %g", value[0], value[1], value[2]);
    return text;
  }

  uint32_t ImuOf(const UlogData& message) {
    const uint8_t multi_id = message.subscription->multi_id;
    const bool has_device = fields_.device_id != nullptr;
    const uint64_t device_id = has_device ? ReadUlogBits(message.data, *fields_.device_id, 0) : 0;
    const auto [known, added] = imu_of_.emplace(std::make_pair(multi_id, device_id),
                                                static_cast<uint32_t>(table_->imu_names.size()));
    if (added) {
      std::string name = message.subscription->topic + "." + std::to_string(multi_id);
      if (has_device) name += " (device_id " + std::to_string(device_id) + ")";
      table_->imu_names.push_back(std::move(name));
      table_->imu_device_ids.push_back(has_device ? static_cast<int64_t>(device_id) : -1);
    }
    return known->second;
  }

  const TopicFields& fields_;
  const SamplesCsvOptions& options_;
  const std::string& shown_;
  SampleTable* table_;
  int64_t number_ = 0;  // Of the topic's data messages so far.
  std::map<std::pair<uint8_t, uint64_t>, uint32_t> imu_of_;
};

}  // namespace

bool LooksLikeUlog(std::string_view head) {
  static constexpr char kMagic[] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
  return head.substr(0, sizeof(kMagic)) == std::string_view(kMagic, sizeof(kMagic));
}

Status ReadUlogSamples(std::string_view bytes, const std::string& source_name,
                       const SamplesCsvOptions& options, SampleTable* table) {
  const std::string shown = PrintableUtf8(source_name);
  if (!options.columns.empty() || !options.imu_column.empty() || !options.overflow_column.empty() ||
      !options.accel_columns.empty()) {
    return Status::BadInput(shown +
                            ": --columns, --imu_column, --hofl_column and --accel_columns are "
                            "for CSV files; a ULog's magnetometer is chosen with --topic");
  }
  UlogLog log;
  Status status = ReadUlog(bytes, source_name, &log);
  if (!status.ok()) return status;
  std::string topic;
  status = ChooseTopic(log, options.topic, shown, &topic);
  if (!status.ok()) return status;
  TopicFields fields;
  FindTopicFields(topic, log.layouts.at(topic), &fields);
  std::vector<uint16_t> wanted;
  for (const auto& [msg_id, subscription] : log.subscriptions) {
    if (subscription.topic == topic) wanted.push_back(msg_id);
  }
  *table = SampleTable();
  table->format = "ulog";
  table->declared_ut_per_value = kUtPerGauss;
  table->source = shown;
  table->columns = fields.columns;
  table->first_line = 1;
  if (fields.accel_m_s2) table->accel_unit = "m/s²";
  if (fields.gyro_rad_s) table->gyro_unit = "rad/s";
  TableBuilder builder(fields, options, shown, table);
  status = ForEachUlogData(bytes, log, wanted,
                           [&builder](const UlogData& message) { return builder.Add(message); });
  if (!status.ok()) return status;
  if (table->values.empty()) {
    return Status::BadInput(shown + ": " + topic + ": every sample was skipped (" +
                            std::to_string(table->skipped_row_count) + ")");
  }
  return Status::Ok();
}

}  // namespace ironfit
