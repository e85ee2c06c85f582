#include "dds_transport/endpoint.h"
#include "dds_transport/transport_qos.h"
#include "dds_transport/wire_capture.h"
#include "realtime/stop_signal.h"

#include <algorithm>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <fastdds/dds/core/status/BaseStatus.hpp>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>

namespace exo::dds::detail {

namespace fdds = eprosima::fastdds::dds;

namespace {

/// With security, the likeliest reason an endpoint is refused: its role's permissions.
std::string permission_hint(const DdsParticipant& participant, const char* action) {
  if (!participant.secure()) return "";
  return std::string{" (with --security: role "} + participant.security_role() + " may not " + action +
         " it, or not in partition " + device_partition(participant.device()) + ")";
}

// Polling keeps this free of listener/condition-variable plumbing; 1 ms is far below discovery times.
template <class CountFn>
// A stop request (SIGINT/SIGTERM) ends the wait as a timeout would: the caller then sees
// rt::stop_requested() and exits as interrupted instead of waiting out the peer timeout.
bool poll_until(CountFn current_count, int count, std::chrono::nanoseconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (current_count() < count) {
    if (std::chrono::steady_clock::now() >= give_up || rt::stop_requested()) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

SampleSource source_of(const fdds::InstanceHandle_t& handle) noexcept {
  SampleSource source;
  std::memcpy(source.writer_guid.data(), handle.value, source.writer_guid.size());
  return source;
}

SampleSource source_of(const eprosima::fastrtps::rtps::GUID_t& guid) noexcept {
  SampleSource source;
  std::memcpy(source.writer_guid.data(), guid.guidPrefix.value, SampleSource::prefix_size);
  std::memcpy(source.writer_guid.data() + SampleSource::prefix_size, guid.entityId.value, 4);
  return source;
}

/// The endpoints matched to one reader or writer, kept from its matched / liveliness events (Fast
/// DDS 2.9 does not implement get_matched_publications). Those events are discovery's, never the
/// control path's: the mutex is taken on a match, a liveliness change or a query only.
class MatchedEndpoints {
 public:
  MatchedEndpoints() { entries_.reserve(8); }

  void matched(const SampleSource& source, int change) {
    std::lock_guard lock(mutex_);
    const auto it = find(source);
    if (change > 0 && it == entries_.end()) entries_.push_back({source, true});
    if (change < 0 && it != entries_.end()) {
      if (it->alive) lost_.fetch_add(1, std::memory_order_relaxed);
      entries_.erase(it);
    }
  }
  void liveliness(const SampleSource& source, bool alive) {
    std::lock_guard lock(mutex_);
    const auto it = find(source);
    if (it == entries_.end()) return;
    if (it->alive && !alive) lost_.fetch_add(1, std::memory_order_relaxed);
    it->alive = alive;
  }
  [[nodiscard]] int count() const {
    std::lock_guard lock(mutex_);
    return static_cast<int>(entries_.size());
  }
  [[nodiscard]] std::vector<SampleSource> all() const {
    std::lock_guard lock(mutex_);
    std::vector<SampleSource> out;
    for (const auto& e : entries_) out.push_back(e.source);
    return out;
  }
  [[nodiscard]] bool alive(const SampleSource& source) const noexcept {
    std::lock_guard lock(mutex_);
    const auto it = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.source == source; });
    return it != entries_.end() && it->alive;
  }
  [[nodiscard]] std::uint64_t lost() const noexcept { return lost_.load(std::memory_order_relaxed); }

 private:
  struct Entry {
    SampleSource source;
    bool alive;
  };
  std::vector<Entry>::iterator find(const SampleSource& source) {
    return std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.source == source; });
  }

  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
  std::atomic<std::uint64_t> lost_{0};
};

}  // namespace

// ------------------------------------------------------------------------------------ writer

class WriterCore::Listener final : public fdds::DataWriterListener {
 public:
  void on_publication_matched(fdds::DataWriter* /*writer*/, const fdds::PublicationMatchedStatus& status) override {
    readers.matched(source_of(status.last_subscription_handle), status.current_count_change);
  }
  MatchedEndpoints readers;
};

WriterCore::WriterCore(DdsParticipant& participant, const std::string& topic_name, TypeFactory make_type,
                       const EndpointOptions& options)
    : participant_(&participant) {
  auto* topic = participant.topic(topic_name, make_type);
  fdds::DataWriterQos qos;
  if (participant.publisher()->get_datawriter_qos_from_profile(options.profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsSetupError("profile: no data_writer profile '" + options.profile + "' in " + participant.qos_file());
  }
  apply_transport(qos, participant.transport());
  listener_ = new Listener();
  writer_ = participant.publisher()->create_datawriter(topic, qos, listener_, fdds::StatusMask::publication_matched());
  if (writer_ == nullptr) {
    delete listener_;
    throw DdsSetupError("writer on '" + topic_name + "' with profile '" + options.profile + "': creation failed" +
                        permission_hint(participant, "publish"));
  }
  participant.attach(this);
}

WriterCore::~WriterCore() {
  if (participant_ != nullptr) {
    participant_->detach(this);
  }
  destroy_entity();
}

void WriterCore::destroy_entity() noexcept {
  if (writer_ != nullptr) {
    writer_->set_listener(nullptr);
    participant_->publisher()->delete_datawriter(writer_);
    writer_ = nullptr;
    participant_ = nullptr;
  }
  delete listener_;
  listener_ = nullptr;
}

std::vector<SampleSource> WriterCore::matched_readers() const {
  return listener_ != nullptr ? listener_->readers.all() : std::vector<SampleSource>{};
}

bool WriterCore::write(const void* sample) noexcept {
  if (writer_ == nullptr) return false;
  try {
    // Fast DDS takes a non-const pointer but only serializes from it.
    return writer_->write(const_cast<void*>(sample));
  } catch (const std::exception&) {
    // Fast DDS 2.9 throws (boost::interprocess_exception, "owner died without unlocking") out of
    // write() when a reader's process was killed while holding its shared-memory port's mutex:
    // a refused write, which the caller counts, not the end of this process.
    return false;
  }
}

// Counted from the listener's own list, never with get_publication_matched_status(): reading a
// status resets its *_change fields, so a read between Fast DDS's update and its listener call
// hands the listener a change of 0 and the match would never be listed (seen: "0 writers
// matched" after the count had reached 1, on a loaded host).
int WriterCore::matched_count() const noexcept {
  return listener_ != nullptr ? listener_->readers.count() : 0;
}

bool WriterCore::wait_for_matched(int count, std::chrono::nanoseconds timeout) const noexcept {
  return poll_until([this] { return matched_count(); }, count, timeout);
}

// ------------------------------------------------------------------------------------ reader

class ReaderCore::Listener final : public fdds::DataReaderListener {
 public:
  Listener(void* sample_storage, Dispatch dispatch_fn, void* dispatch_context)
      : sample(sample_storage), dispatch(dispatch_fn), context(dispatch_context) {}

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    // Take until empty: one notification may stand for several samples.
    // A plain type over data-sharing is copied without a decode: nothing captured must then not
    // be the previous sample's bytes.
    for (detail::forget_captured_wire_bytes();
         reader->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK;
         detail::forget_captured_wire_bytes()) {
      if (info.valid_data) {
        detail::set_dispatched_source_timestamp_ns(info.source_timestamp.to_ns());
        // publication_handle is the writer's GUID; the sample identity carries it too.
        dispatch(context, info.publication_handle.isDefined() ? source_of(info.publication_handle)
                                                              : source_of(info.sample_identity.writer_guid()));
      }
    }
  }
  void on_subscription_matched(fdds::DataReader* /*reader*/, const fdds::SubscriptionMatchedStatus& status) override {
    writers.matched(source_of(status.last_publication_handle), status.current_count_change);
  }
  void on_liveliness_changed(fdds::DataReader* /*reader*/, const fdds::LivelinessChangedStatus& status) override {
    // A writer that lost its lease moves from alive to not alive; one that asserts it again back.
    if (status.not_alive_count_change > 0 || status.alive_count_change < 0) {
      writers.liveliness(source_of(status.last_publication_handle), false);
    } else if (status.alive_count_change > 0) {
      writers.liveliness(source_of(status.last_publication_handle), true);
    }
  }
  MatchedEndpoints writers;
  void on_sample_lost(fdds::DataReader* /*reader*/, const fdds::SampleLostStatus& status) override {
    lost.fetch_add(static_cast<std::uint64_t>(status.total_count_change), std::memory_order_relaxed);
  }

  void* sample;
  Dispatch dispatch;
  void* context;
  std::atomic<std::uint64_t> lost{0};
};

ReaderCore::ReaderCore(DdsParticipant& participant, const std::string& topic_name, TypeFactory make_type,
                       const EndpointOptions& options, void* sample, Dispatch dispatch, void* context)
    : participant_(&participant) {
  auto* topic = participant.topic(topic_name, make_type);
  fdds::DataReaderQos qos;
  if (participant.subscriber()->get_datareader_qos_from_profile(options.profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsSetupError("profile: no data_reader profile '" + options.profile + "' in " + participant.qos_file());
  }
  apply_transport(qos, participant.transport());
  listener_ = new Listener(sample, dispatch, context);
  const auto mask = fdds::StatusMask::data_available() << fdds::StatusMask::sample_lost()
                    << fdds::StatusMask::subscription_matched() << fdds::StatusMask::liveliness_changed();
  reader_ = participant.subscriber()->create_datareader(topic, qos, listener_, mask);
  if (reader_ == nullptr) {
    delete listener_;
    throw DdsSetupError("reader on '" + topic_name + "' with profile '" + options.profile + "': creation failed" +
                        permission_hint(participant, "read"));
  }
  participant.attach(this);
}

ReaderCore::~ReaderCore() {
  if (participant_ != nullptr) {
    participant_->detach(this);
  }
  destroy_entity();
}

void ReaderCore::destroy_entity() noexcept {
  if (reader_ != nullptr) {
    reader_->set_listener(nullptr);
    participant_->subscriber()->delete_datareader(reader_);
    reader_ = nullptr;
    participant_ = nullptr;
  }
  delete listener_;
  listener_ = nullptr;
}

// From the listener's list, for the reason given at WriterCore::matched_count().
int ReaderCore::matched_count() const noexcept {
  return listener_ != nullptr ? listener_->writers.count() : 0;
}

bool ReaderCore::wait_for_matched(int count, std::chrono::nanoseconds timeout) const noexcept {
  return poll_until([this] { return matched_count(); }, count, timeout);
}

std::uint64_t ReaderCore::lost_samples() const noexcept {
  return listener_ != nullptr ? listener_->lost.load(std::memory_order_relaxed) : 0;
}

std::vector<SampleSource> ReaderCore::matched_writers() const {
  return listener_ != nullptr ? listener_->writers.all() : std::vector<SampleSource>{};
}

bool ReaderCore::writer_alive(const SampleSource& writer) const noexcept {
  return listener_ != nullptr && listener_->writers.alive(writer);
}

std::uint64_t ReaderCore::writers_lost() const noexcept {
  return listener_ != nullptr ? listener_->writers.lost() : 0;
}

}  // namespace exo::dds::detail
