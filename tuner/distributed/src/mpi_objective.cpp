#include "syntune/distributed/mpi_objective.hpp"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "syntune/optimisers/stop_reason.hpp"

namespace syntune::distributed {

using optimisers::Evaluation;
using optimisers::EvaluationStatus;
using optimisers::Objective;

namespace {

constexpr int kWorkTag = 1;
constexpr int kAnswerTag = 2;
constexpr int kStopTag = 3;
constexpr int kCancelTag = 4;
// A whole evaluation's status code for one the cancel cut short (failed, interrupted).
constexpr double kInterruptedCode = 4;
// Between two looks for a message: short against a simulation (milliseconds), long
// enough that an idle rank does not spin a core that another rank needs.
constexpr auto kPoll = std::chrono::microseconds(50);
// A busy worker's look for a cancel: its item's simulations need the cores, and a
// millisecond's delay is nothing against a job's stop.
constexpr auto kCancelPoll = std::chrono::milliseconds(1);

EvaluationStatus status_of(double code) {
  switch (static_cast<int>(code)) {
    case 0:
      return EvaluationStatus::ok;
    case 1:
      return EvaluationStatus::diverged;
    case 2:
      return EvaluationStatus::pruned;
    default:
      return EvaluationStatus::failed;
  }
}

double code_of(EvaluationStatus status) {
  switch (status) {
    case EvaluationStatus::ok:
      return 0;
    case EvaluationStatus::diverged:
      return 1;
    case EvaluationStatus::pruned:
      return 2;
    case EvaluationStatus::failed:
      return 3;
  }
  return 3;
}

optimisers::PartStatus part_status_of(double code) {
  switch (static_cast<int>(code)) {
    case 0:
      return optimisers::PartStatus::completed;
    case 1:
      return optimisers::PartStatus::diverged;
    case 2:
      return optimisers::PartStatus::stopped;
    case 3:
      return optimisers::PartStatus::refused;
    case 5:
      return optimisers::PartStatus::interrupted;
    default:
      return optimisers::PartStatus::threw;
  }
}

double part_code_of(optimisers::PartStatus status) {
  switch (status) {
    case optimisers::PartStatus::completed:
      return 0;
    case optimisers::PartStatus::diverged:
      return 1;
    case optimisers::PartStatus::stopped:
      return 2;
    case optimisers::PartStatus::refused:
      return 3;
    case optimisers::PartStatus::threw:
      return 4;
    case optimisers::PartStatus::interrupted:
      return 5;
  }
  return 4;
}

std::vector<double> receive(const MPI_Status& status) {
  int count = 0;
  MPI_Get_count(&status, MPI_DOUBLE, &count);
  std::vector<double> data(static_cast<std::size_t>(count));
  MPI_Recv(data.data(), count, MPI_DOUBLE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return data;
}

}  // namespace

struct MpiObjective::Call {
  enum class Kind { whole = 0, residuals = 1, part = 2 };
  Call(Kind kind_, std::span<const double> z_, double prune, std::span<double> r_)
      : kind(kind_), z(z_), prune_above(prune), r(r_) {}
  Kind kind;
  std::span<const double> z;
  double prune_above;
  std::span<double> r;                 ///< residuals: where they go
  std::size_t part = 0;                ///< part: which one
  std::vector<double> earlier;         ///< part: the costs of the parts before it
  Evaluation answer;                   ///< whole, residuals
  optimisers::PartResult part_answer;  ///< part
  bool done = false;
  std::condition_variable finished;
};

MpiObjective::MpiObjective(const MpiRuntime& mpi, const Objective& local,
                           const std::atomic<bool>* stop,
                           std::optional<std::chrono::steady_clock::time_point> deadline)
    : local_(local),
      parted_(dynamic_cast<const optimisers::PartedObjective*>(&local)),
      stop_(stop),
      deadline_(deadline),
      workers_(mpi.size() - 1) {
  if (mpi.rank() != 0) throw std::logic_error("MpiObjective runs on rank 0 only");
  if (workers_ > 0) thread_ = std::thread([this] { dispatcher(); });
}

MpiObjective::~MpiObjective() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool MpiObjective::interrupted() const {
  return optimisers::outside_stop(stop_, deadline_) != optimisers::OwnStop::none;
}

long MpiObjective::dispatched() const {
  const std::lock_guard lock(mutex_);
  return dispatched_;
}

double MpiObjective::busy_seconds() const {
  const std::lock_guard lock(mutex_);
  return busy_seconds_;
}

Evaluation MpiObjective::evaluate(std::span<const double> z, double prune_above) const {
  if (workers_ == 0) return local_.evaluate(z, prune_above);
  if (!parted_ || parted_->part_count() < 2) {
    Call call(Call::Kind::whole, z, prune_above, {});
    run({&call});
    return call.answer;
  }
  // the parts (scenarios) of one candidate: all at once on idle workers when none depends
  // on another, else one after another, each with the costs before it; then combined here,
  // in order, as PartedObjective::evaluate combines them
  const std::size_t n = parted_->part_count();
  std::vector<optimisers::PartResult> parts;
  if (!optimisers::PartedObjective::parts_depend_on_earlier(prune_above)) {
    std::vector<std::unique_ptr<Call>> calls;
    std::vector<Call*> batch;
    for (std::size_t k = 0; k < n; ++k) {
      calls.push_back(
          std::make_unique<Call>(Call::Kind::part, z, prune_above, std::span<double>()));
      calls.back()->part = k;
      batch.push_back(calls.back().get());
    }
    run(batch);
    for (const auto& c : calls) {
      parts.push_back(c->part_answer);
      if (optimisers::ends_evaluation(parts.back().status)) break;
    }
  } else {
    std::vector<double> earlier;
    for (std::size_t k = 0; k < n; ++k) {
      Call call(Call::Kind::part, z, prune_above, {});
      call.part = k;
      call.earlier = earlier;
      run({&call});
      parts.push_back(call.part_answer);
      if (optimisers::ends_evaluation(parts.back().status)) break;
      earlier.push_back(parts.back().cost);
    }
  }
  return parted_->combine(parts, prune_above);
}

Evaluation MpiObjective::residuals(std::span<const double> z, std::span<double> r) const {
  if (workers_ == 0) return local_.residuals(z, r);
  Call call(Call::Kind::residuals, z, INFINITY, r);
  run({&call});
  return call.answer;
}

void MpiObjective::run(const std::vector<Call*>& calls) const {
  std::unique_lock lock(mutex_);
  for (Call* call : calls) queue_.push_back(call);
  wake_.notify_all();
  for (Call* call : calls) call->finished.wait(lock, [&] { return call->done; });
}

void MpiObjective::dispatcher() {
  using Clock = std::chrono::steady_clock;
  std::vector<Call*> busy(static_cast<std::size_t>(workers_) + 1, nullptr);  // by rank
  std::vector<Clock::time_point> sent(busy.size());
  std::vector<char> cancelled(busy.size(), 0);  // the item in flight was sent its cancel
  // a cancel is sent without waiting (the worker may be sending a long answer meanwhile)
  std::vector<MPI_Request> cancels(busy.size(), MPI_REQUEST_NULL);
  int in_flight = 0;
  std::vector<int> to_send;
  std::vector<double> message;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      if (in_flight == 0) wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_ && queue_.empty() && in_flight == 0) break;
      if (interrupted()) {  // nothing more goes out: a queued call is answered here
        for (; !queue_.empty(); queue_.pop_front()) {
          Call& call = *queue_.front();
          call.part_answer = {0.0, optimisers::PartStatus::interrupted, 0.0};
          call.answer = {std::numeric_limits<double>::max(), EvaluationStatus::failed, 0, true};
          std::fill(call.r.begin(), call.r.end(), 0.0);
          call.done = true;
          call.finished.notify_all();
        }
      }
      for (int w = 1; w <= workers_ && !queue_.empty(); ++w) {
        if (busy[w]) continue;
        busy[w] = queue_.front();
        queue_.pop_front();
        to_send.push_back(w);
      }
    }
    for (const int w : to_send) {  // a call's fields are its caller's until it is done
      const Call& call = *busy[w];
      message.assign({static_cast<double>(call.kind), call.prune_above,
                      static_cast<double>(call.part), static_cast<double>(call.earlier.size())});
      message.insert(message.end(), call.earlier.begin(), call.earlier.end());
      message.insert(message.end(), call.z.begin(), call.z.end());
      MPI_Send(message.data(), static_cast<int>(message.size()), MPI_DOUBLE, w, kWorkTag,
               MPI_COMM_WORLD);
      sent[w] = Clock::now();
      ++in_flight;
    }
    to_send.clear();
    if (interrupted()) {
      for (int w = 1; w <= workers_; ++w) {
        if (!busy[w] || cancelled[w]) continue;
        if (cancels[w] != MPI_REQUEST_NULL) MPI_Wait(&cancels[w], MPI_STATUS_IGNORE);
        MPI_Isend(nullptr, 0, MPI_DOUBLE, w, kCancelTag, MPI_COMM_WORLD, &cancels[w]);
        cancelled[w] = 1;
      }
    }
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kAnswerTag, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      std::this_thread::sleep_for(kPoll);
      continue;
    }
    const std::vector<double> answer = receive(status);
    Call& call = *busy[status.MPI_SOURCE];
    busy[status.MPI_SOURCE] = nullptr;
    cancelled[status.MPI_SOURCE] = 0;
    --in_flight;
    if (call.kind == Call::Kind::part) {  // {cost, part status, violation, threw}
      call.part_answer = {answer.at(0), part_status_of(answer.at(1)), answer.at(2)};
    } else {  // {cost, status, simulations, threw, residuals …}
      call.answer.cost = answer.at(0);
      call.answer.status = status_of(answer.at(1));
      call.answer.simulations = static_cast<int>(answer.at(2));
      call.answer.interrupted = answer.at(1) == kInterruptedCode;
    }
    if (call.kind == Call::Kind::residuals) {
      for (std::size_t k = 0; k < call.r.size() && 4 + k < answer.size(); ++k) {
        call.r[k] = answer[4 + k];
      }
    }
    const double busy_for =
        std::chrono::duration<double>(Clock::now() - sent[status.MPI_SOURCE]).count();
    const std::lock_guard lock(mutex_);
    ++dispatched_;
    busy_seconds_ += busy_for;
    call.done = true;
    call.finished.notify_all();
  }
  // an idle worker takes its last cancel (and drops it) before the stop message
  MPI_Waitall(static_cast<int>(cancels.size()), cancels.data(), MPI_STATUSES_IGNORE);
  for (int w = 1; w <= workers_; ++w) {
    MPI_Send(nullptr, 0, MPI_DOUBLE, w, kStopTag, MPI_COMM_WORLD);
  }
}

void serve_evaluations(const MpiRuntime& mpi, const Objective& objective,
                       std::atomic<bool>* cancelled) {
  if (mpi.rank() == 0) throw std::logic_error("serve_evaluations runs on the workers only");
  std::vector<double> r(objective.residual_count());
  std::vector<double> answer;
  const auto* parted = dynamic_cast<const optimisers::PartedObjective*>(&objective);
  for (;;) {
    MPI_Status status;
    for (int flag = 0; !flag;) {
      MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
      if (!flag) std::this_thread::sleep_for(kPoll);
    }
    const std::vector<double> item = receive(status);
    if (status.MPI_TAG == kStopTag) return;
    if (status.MPI_TAG == kCancelTag) continue;  // for an item already answered
    const int kind = static_cast<int>(item.at(0));
    const double prune_above = item.at(1);
    const auto part = static_cast<std::size_t>(item.at(2));
    const auto n_earlier = static_cast<std::size_t>(item.at(3));
    const std::span<const double> earlier(item.data() + 4, n_earlier);
    const std::span<const double> z(item.data() + 4 + n_earlier, item.size() - 4 - n_earlier);
    const auto compute = [&] {
      Evaluation e;
      bool threw = false;
      try {
        if (kind == 2) {
          if (!parted) throw std::logic_error("a part asked of an objective without parts");
          const optimisers::PartResult p = parted->evaluate_part(z, part, prune_above, earlier);
          e.cost = p.cost;
          answer.assign({p.cost, part_code_of(p.status), p.violation, 0.0});
        } else {
          e = kind == 1 ? objective.residuals(z, r) : objective.evaluate(z, prune_above);
        }
      } catch (...) {  // contained here, as the Objective contract asks of the objective
        threw = true;
        std::fill(r.begin(), r.end(), 0.0);
        e.cost = std::numeric_limits<double>::max();
        e.status = EvaluationStatus::failed;
        e.simulations = objective.simulations_per_evaluation();
      }
      if (kind == 2 && threw) {
        answer.assign({0.0, part_code_of(optimisers::PartStatus::threw), 0.0, 1.0});
      } else if (kind != 2) {
        answer.assign({e.cost, e.interrupted ? kInterruptedCode : code_of(e.status),
                       static_cast<double>(e.simulations), threw ? 1.0 : 0.0});
        if (kind == 1) answer.insert(answer.end(), r.begin(), r.end());
      }
    };
    if (cancelled == nullptr) {
      compute();
    } else {  // the item on a thread of its own; this one makes every MPI call
      cancelled->store(false);
      std::atomic<bool> done{false};
      std::thread run([&] {
        compute();
        done.store(true);
      });
      while (!done.load()) {
        int flag = 0;
        MPI_Status cancel;
        MPI_Iprobe(0, kCancelTag, MPI_COMM_WORLD, &flag, &cancel);
        if (flag) {
          (void)receive(cancel);
          cancelled->store(true);
        } else {
          std::this_thread::sleep_for(kCancelPoll);
        }
      }
      run.join();
    }
    MPI_Send(answer.data(), static_cast<int>(answer.size()), MPI_DOUBLE, 0, kAnswerTag,
             MPI_COMM_WORLD);
  }
}

}  // namespace syntune::distributed
