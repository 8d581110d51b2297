#include "syntune/distributed/mpi_objective.hpp"

#include <mpi.h>

#include <chrono>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

namespace syntune::distributed {

using optimisers::Evaluation;
using optimisers::EvaluationStatus;
using optimisers::Objective;

namespace {

constexpr int kWorkTag = 1;
constexpr int kAnswerTag = 2;
constexpr int kStopTag = 3;
// Between two looks for a message: short against a simulation (milliseconds), long
// enough that an idle rank does not spin a core that another rank needs.
constexpr auto kPoll = std::chrono::microseconds(50);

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
  Call(std::span<const double> z_, double prune, bool residuals_, std::span<double> r_)
      : z(z_), prune_above(prune), residuals(residuals_), r(r_) {}
  std::span<const double> z;
  double prune_above;
  bool residuals;
  std::span<double> r;
  Evaluation answer;
  bool done = false;
  std::condition_variable finished;
};

MpiObjective::MpiObjective(const MpiRuntime& mpi, const Objective& local)
    : local_(local), workers_(mpi.size() - 1) {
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

long MpiObjective::dispatched() const {
  const std::lock_guard lock(mutex_);
  return dispatched_;
}

double MpiObjective::busy_seconds() const {
  const std::lock_guard lock(mutex_);
  return busy_seconds_;
}

double MpiObjective::utilisation() const {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  const std::lock_guard lock(mutex_);
  return workers_ > 0 && elapsed > 0 ? busy_seconds_ / (workers_ * elapsed) : 0.0;
}

Evaluation MpiObjective::evaluate(std::span<const double> z, double prune_above) const {
  if (workers_ == 0) return local_.evaluate(z, prune_above);
  Call call(z, prune_above, false, {});
  return run(call);
}

Evaluation MpiObjective::residuals(std::span<const double> z, std::span<double> r) const {
  if (workers_ == 0) return local_.residuals(z, r);
  Call call(z, INFINITY, true, r);
  return run(call);
}

Evaluation MpiObjective::run(Call& call) const {
  std::unique_lock lock(mutex_);
  queue_.push_back(&call);
  wake_.notify_all();
  call.finished.wait(lock, [&] { return call.done; });
  return call.answer;
}

void MpiObjective::dispatcher() {
  using Clock = std::chrono::steady_clock;
  std::vector<Call*> busy(static_cast<std::size_t>(workers_) + 1, nullptr);  // by rank
  std::vector<Clock::time_point> sent(busy.size());
  int in_flight = 0;
  std::vector<int> to_send;
  std::vector<double> message;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      if (in_flight == 0) wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_ && queue_.empty() && in_flight == 0) break;
      for (int w = 1; w <= workers_ && !queue_.empty(); ++w) {
        if (busy[w]) continue;
        busy[w] = queue_.front();
        queue_.pop_front();
        to_send.push_back(w);
      }
    }
    for (const int w : to_send) {  // a call's fields are its caller's until it is done
      const Call& call = *busy[w];
      message.assign({call.residuals ? 1.0 : 0.0, call.prune_above});
      message.insert(message.end(), call.z.begin(), call.z.end());
      MPI_Send(message.data(), static_cast<int>(message.size()), MPI_DOUBLE, w, kWorkTag,
               MPI_COMM_WORLD);
      sent[w] = Clock::now();
      ++in_flight;
    }
    to_send.clear();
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
    --in_flight;
    call.answer.cost = answer.at(0);
    call.answer.status = status_of(answer.at(1));
    call.answer.simulations = static_cast<int>(answer.at(2));
    if (call.residuals) {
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
  for (int w = 1; w <= workers_; ++w) {
    MPI_Send(nullptr, 0, MPI_DOUBLE, w, kStopTag, MPI_COMM_WORLD);
  }
}

void serve_evaluations(const MpiRuntime& mpi, const Objective& objective) {
  if (mpi.rank() == 0) throw std::logic_error("serve_evaluations runs on the workers only");
  std::vector<double> r(objective.residual_count());
  std::vector<double> answer;
  for (;;) {
    MPI_Status status;
    for (int flag = 0; !flag;) {
      MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
      if (!flag) std::this_thread::sleep_for(kPoll);
    }
    const std::vector<double> item = receive(status);
    if (status.MPI_TAG == kStopTag) return;
    const bool residuals = item.at(0) != 0.0;
    const std::span<const double> z(item.data() + 2, item.size() - 2);
    Evaluation e;
    bool threw = false;
    try {
      e = residuals ? objective.residuals(z, r) : objective.evaluate(z, item.at(1));
    } catch (...) {  // contained here, as the Objective contract asks of the objective
      threw = true;
      e.cost = std::numeric_limits<double>::max();
      e.status = EvaluationStatus::failed;
      e.simulations = objective.simulations_per_evaluation();
    }
    answer.assign(
        {e.cost, code_of(e.status), static_cast<double>(e.simulations), threw ? 1.0 : 0.0});
    if (residuals) answer.insert(answer.end(), r.begin(), r.end());
    MPI_Send(answer.data(), static_cast<int>(answer.size()), MPI_DOUBLE, 0, kAnswerTag,
             MPI_COMM_WORLD);
  }
}

}  // namespace syntune::distributed
