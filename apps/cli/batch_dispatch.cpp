#include "batch_dispatch.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "boldray/util/error.h"

#ifdef BOLDRAY_HAS_MPI
#include <mpi.h>
#endif

namespace boldray::cli {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// Renders runs taken from `next` until none is left (rank 0's share of an MPI batch, or all of a
/// single-process one).
void renderShare(const std::vector<batch::BidsRun>& runs, std::atomic<std::size_t>& next,
                 const RenderRun& render, std::vector<batch::RunOutcome>& outcomes,
                 std::mutex& reporting, const RunFinished& finished) {
  for (std::size_t i = next++; i < runs.size(); i = next++) {
    const auto start = std::chrono::steady_clock::now();
    batch::RunOutcome outcome = render(runs[i]);
    const std::lock_guard lock(reporting);
    finished(i, outcome, secondsSince(start), 0);
    outcomes[i] = std::move(outcome);
  }
}

}  // namespace

std::vector<batch::RunOutcome> renderAll(const std::vector<batch::BidsRun>& runs,
                                         const RenderRun& render, const RunFinished& finished) {
  std::vector<batch::RunOutcome> outcomes(runs.size());
  std::atomic<std::size_t> next{0};
  std::mutex reporting;
  renderShare(runs, next, render, outcomes, reporting, finished);
  return outcomes;
}

#ifndef BOLDRAY_HAS_MPI

MpiJob::MpiJob() = default;
MpiJob::~MpiJob() = default;
std::vector<batch::RunOutcome> MpiJob::distribute(const std::vector<batch::BidsRun>& runs,
                                                  const RenderRun& render,
                                                  const RunFinished& finished) {
  return renderAll(runs, render, finished);
}

#else

namespace {

enum Tag : int { kReady = 1, kResult = 2, kWork = 3, kStop = 4 };

void send(const std::string& text, int rank, Tag tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, rank, tag, MPI_COMM_WORLD);
}

/// Receives the message `status` announced (MPI_Probe or MPI_Iprobe).
std::string receive(MPI_Status& status) {
  int size = 0;
  MPI_Get_count(&status, MPI_CHAR, &size);
  std::string text(static_cast<std::size_t>(size), '\0');
  MPI_Recv(text.data(), size, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return text;
}

/// True when a launcher started this process as one rank of several.
bool launchedByMpirun() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name)) return true;
  return false;
}

/// Rank 0's messages: a run for each rank that asks, until none is left; then stop. Polls
/// with a pause rather than blocking in MPI_Recv, whose busy wait would take a core from the
/// runs rank 0 renders meanwhile.
void serveRanks(int size, const std::vector<batch::BidsRun>& runs, std::atomic<std::size_t>& next,
                std::vector<batch::RunOutcome>& outcomes, std::mutex& reporting,
                const RunFinished& finished) {
  std::vector<std::chrono::steady_clock::time_point> started(static_cast<std::size_t>(size));
  for (int working = size - 1; working > 0;) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    const int from = status.MPI_SOURCE;
    const std::string text = receive(status);
    if (status.MPI_TAG == kResult) {
      const nlohmann::json result = nlohmann::json::parse(text);
      const auto i = result["index"].get<std::size_t>();
      batch::RunOutcome outcome{result["record"], result["failed"], result["skipped"]};
      const std::lock_guard lock(reporting);
      finished(i, outcome, secondsSince(started[static_cast<std::size_t>(from)]), from);
      outcomes[i] = std::move(outcome);
    }
    if (const std::size_t i = next++; i < runs.size()) {
      started[static_cast<std::size_t>(from)] = std::chrono::steady_clock::now();
      send(nlohmann::json{{"index", i}, {"run", batch::runToJson(runs[i])}}.dump(), from, kWork);
    } else {
      send("", from, kStop);
      --working;
    }
  }
}

/// A rank above 0: asks for a run, renders it, returns its record, until told to stop.
void serveRank0(const RenderRun& render) {
  send("", 0, kReady);
  for (;;) {
    MPI_Status status;
    MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
    const std::string text = receive(status);
    if (status.MPI_TAG == kStop) return;
    const nlohmann::json work = nlohmann::json::parse(text);
    const batch::RunOutcome outcome = render(batch::runFromJson(work["run"]));
    send(nlohmann::json{{"index", work["index"]},
                        {"record", outcome.record},
                        {"failed", outcome.failed},
                        {"skipped", outcome.skipped}}
             .dump(),
         0, kResult);
  }
}

}  // namespace

MpiJob::MpiJob() {
  if (!launchedByMpirun()) return;
  int provided = 0;
  // Rank 0 talks to the others from a thread of its own while its main thread renders.
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
  initialized_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (provided < MPI_THREAD_SERIALIZED && size_ > 1 && rank_ == 0)
    std::fprintf(stderr, "boldray batch: this MPI gives no threads: rank 0 only hands runs out\n");
}

MpiJob::~MpiJob() {
  if (initialized_) MPI_Finalize();
}

std::vector<batch::RunOutcome> MpiJob::distribute(const std::vector<batch::BidsRun>& runs,
                                                  const RenderRun& render,
                                                  const RunFinished& finished) {
  if (!active()) return renderAll(runs, render, finished);
  if (rank_ != 0) {
    try {
      serveRank0(render);
    } catch (const std::exception& e) {
      // Only a stop of the whole batch gets here (an interrupt, an unwritable folder): the
      // job cannot finish without this rank's run.
      std::fprintf(stderr, "boldray batch: rank %d: %s\n", rank_, e.what());
      MPI_Abort(MPI_COMM_WORLD, 1);
    }
    return {};
  }
  std::vector<batch::RunOutcome> outcomes(runs.size());
  std::atomic<std::size_t> next{0};
  std::mutex reporting;
  int provided = 0;
  MPI_Query_thread(&provided);
  std::thread server([&] { serveRanks(size_, runs, next, outcomes, reporting, finished); });
  try {
    if (provided >= MPI_THREAD_SERIALIZED)
      renderShare(runs, next, render, outcomes, reporting, finished);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "boldray batch: rank 0: %s\n", e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  server.join();
  return outcomes;
}

#endif

}  // namespace boldray::cli
