#pragma once
/// The core of a reactive process (exo-observer, exo-controller): one output per input sample,
/// written from the transport's callback so the chain adds no queueing (docs/design.md, "Step
/// order"). What a process does is its Stepper; the gate, the lockstep cache and the counters are
/// the same for both and live here. No Fast DDS: the transport calls on_input() and the core
/// writes through an Outbox (transport.h).
///
/// A Stepper is a const object with
///   using Input, Output, State;                               the IDL samples and its state
///   State initial_state() const noexcept;
///   static bool finite(const Input&) noexcept;                 NaN/Inf anywhere: rejected
///   static std::uint64_t seq(const Input&) noexcept;           the sample index k
///   Output step(const Input&, State&) const noexcept;         the math, for one sample
///   static void stamp(Output&, std::int64_t received_ns, std::int64_t published_ns) noexcept;
/// and optionally
///   bool plausible(const Input&) const noexcept;               outside its physical range: rejected
///
/// Over DDS every input comes with its SampleSource: once the process matched its one peer
/// (accept_from), a sample from any other writer is refused as foreign, counted, and leaves the
/// loop's state untouched; before that, every sourced sample is refused (docs/design.md, "Peers").
///
/// Every output says which of the 64 seqs before its own reached this process and which this
/// process answered (Output::inputs_seen_mask, outputs_published_mask; seq_history.h).
///
/// After construction on_input() allocates nothing and locks nothing (proven by
/// tests/unit/reactive/reactive_core_test.cpp).

#include <atomic>
#include <cstdint>
#include <utility>

#include "process_support/input_sequence.h"
#include "process_support/node_counters.h"
#include "process_support/peer_gate.h"
#include "process_support/seq_history.h"
#include "process_support/transport.h"

namespace exo {

/// What on_input() did with a sample (InputVerdict: fresh, repeat, stale, rejected).
using ReactiveStatus = InputVerdict;

template <class Stepper>
class ReactiveCore {
 public:
  using Input = typename Stepper::Input;
  using Output = typename Stepper::Output;
  /// The clock of the publish stamp (realtime/clock.h's now_ns in a process, a fake in tests).
  using Clock = std::int64_t (*)() noexcept;

  /// Everything that changes from one sample to the next.
  struct State {
    typename Stepper::State stepper;
    Output last_output{};  ///< the answer to the newest fresh input, resent for a repeat of it
  };

  ReactiveCore(Stepper stepper, Outbox<Output>& outbox, NodeCounters& counters, Clock clock, InputWindow window = {})
      : stepper_(std::move(stepper)),
        outbox_(outbox),
        counters_(counters),
        clock_(clock),
        gate_(counters, window),
        state_{stepper_.initial_state(), Output{}} {}

  /// The one writer whose samples are used from now on (the writer matched at start). Call it
  /// once, before the peers see this process RUNNING.
  void accept_from(const SampleSource& peer) noexcept { peer_gate_.accept_from(peer); }
  [[nodiscard]] bool has_peer() const noexcept { return peer_gate_.has_peer(); }
  [[nodiscard]] const SampleSource& peer() const noexcept { return peer_gate_.peer(); }

  /// A sample from the transport with its sender: foreign (counted, nothing else happens) unless
  /// it comes from the peer; otherwise on_input(input, received_ns).
  ReactiveStatus on_input(const Input& input, std::int64_t received_ns, const SampleSource& source) noexcept {
    if (!peer_gate_.admit(source)) return ReactiveStatus::foreign;
    return on_input(input, received_ns);
  }
  /// The first foreign writer seen, once there was one (for the process's one warning).
  [[nodiscard]] const SampleSource* first_foreign() const noexcept { return peer_gate_.first_foreign(); }

  /// One input sample, received at `received_ns`:
  ///   fresh    stepped on; its output written and cached (a skipped seq is counted lost);
  ///   repeat   the newest input again (a lockstep resend): the cached output written again;
  ///   stale    older than the newest: dropped, counted;
  ///   rejected a NaN/Inf in it: dropped, counted;
  ///   implausible  outside the stepper's physical range: dropped, counted;
  ///   future / ancient  seq beyond the window ahead / behind (input_sequence.h): dropped, counted.
  /// A write the transport refuses is counted in counters.failed_writes.
  ReactiveStatus on_input(const Input& input, std::int64_t received_ns) noexcept {
    const bool finite = Stepper::finite(input);
    const std::uint64_t seq = Stepper::seq(input);
    if constexpr (requires { stepper_.plausible(input); }) {
      if (finite && !stepper_.plausible(input)) {
        saturating_add(counters_.implausible_inputs);
        seen_.mark(seq);
        return ReactiveStatus::implausible;
      }
    }
    const ReactiveStatus status = gate_.admit(finite, seq);
    // Far outside the window a seq says nothing about the samples around the newest one.
    if (status != ReactiveStatus::future && status != ReactiveStatus::ancient) seen_.mark(seq);
    if (status == ReactiveStatus::repeat) write(state_.last_output);
    if (status != ReactiveStatus::fresh) return status;
    Output out = stepper_.step(input, state_.stepper);
    out.inputs_seen_mask(seen_.mask_before(seq));
    out.outputs_published_mask(published_.mask_before(seq));
    Stepper::stamp(out, received_ns, clock_());
    if (write(out)) published_.mark(seq);
    state_.last_output = out;
    gate_.processed(seq);
    return status;
  }

  [[nodiscard]] const Stepper& stepper() const noexcept { return stepper_; }
  [[nodiscard]] const State& state() const noexcept { return state_; }

 private:
  bool write(const Output& sample) noexcept {
    if (outbox_.write(sample)) return true;
    saturating_add(counters_.failed_writes);
    return false;
  }

  const Stepper stepper_;
  Outbox<Output>& outbox_;
  NodeCounters& counters_;
  Clock clock_;
  InputSequence gate_;
  State state_;
  PeerGate peer_gate_{counters_.foreign_inputs};
  SeqHistory seen_;       ///< inputs from the peer that reached on_input
  SeqHistory published_;  ///< inputs answered with an output the transport took
};

}  // namespace exo
