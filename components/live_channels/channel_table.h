#pragma once
/// The live channels as data, for registering them, for the documentation and for checking a
/// layout against them: each AllChannels message's names, topics, schemas and fields.

#include <string>
#include <vector>

#include "live_channels/channel_codec.h"

namespace exo::live {

struct ChannelDescription {
  ChannelName channel;
  bool per_sample = false;  ///< one message per logged record (else periodic)
  std::string cdr_topic, json_topic;
  std::string ros2msg_schema_name, json_schema_name;
  std::string ros2msg_schema, json_schema;
  std::vector<FieldDescription> fields;
};

/// Every channel, in AllChannels order.
std::vector<ChannelDescription> channel_table();

/// The Markdown table of docs/live_channels.md: one row per channel with its topics, schema names
/// and fields ("type name", and the ros2msg name where it differs).
std::string channel_table_markdown();

}  // namespace exo::live
