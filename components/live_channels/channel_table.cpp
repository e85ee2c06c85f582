#include "live_channels/channel_table.h"

#include <tuple>

#include <fmt/format.h>

namespace exo::live {

namespace {
template <typename M>
ChannelDescription describe(bool per_sample) {
  ChannelDescription d;
  d.channel = M::channel;
  d.per_sample = per_sample;
  d.cdr_topic = cdr_topic(M::channel);
  d.json_topic = json_topic(M::channel);
  d.ros2msg_schema_name = exo::live::ros2msg_schema_name(M::channel);
  d.json_schema_name = exo::live::json_schema_name(M::channel);
  d.ros2msg_schema = ros2msg_schema<M>();
  d.json_schema = exo::live::json_schema<M>();
  for_each_field<M>([&d](std::string_view name, std::string_view type) { d.fields.push_back({name, ros2_field_name(name), type}); });
  return d;
}

template <typename M>
constexpr bool is_sample_channel() {
  return []<typename... Ms>(std::tuple<Ms...>*) { return (std::is_same_v<M, Ms> || ...); }(
      static_cast<SampleChannels*>(nullptr));
}
}  // namespace

std::vector<ChannelDescription> channel_table() {
  std::vector<ChannelDescription> table;
  [&table]<typename... Ms>(std::tuple<Ms...>*) { (table.push_back(describe<Ms>(is_sample_channel<Ms>())), ...); }(
      static_cast<AllChannels*>(nullptr));
  return table;
}

std::string channel_table_markdown() {
  std::string text = "| topics | schema names | published | fields |\n|---|---|---|---|\n";
  for (const ChannelDescription& d : channel_table()) {
    std::string fields;
    for (const FieldDescription& f : d.fields) {
      if (!fields.empty()) fields += ", ";
      fields += fmt::format("`{} {}`", f.ros2_type, f.name);
      if (f.ros2_name != f.name) fields += fmt::format(" (cdr `{}`)", f.ros2_name);
    }
    text += fmt::format("| `{}`<br>`{}` | `{}`<br>`{}` | {} | {} |\n", d.cdr_topic, d.json_topic,
                        d.ros2msg_schema_name, d.json_schema_name, d.per_sample ? "per record" : "periodic",
                        fields);
  }
  return text;
}

}  // namespace exo::live
