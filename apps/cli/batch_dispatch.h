#pragma once
// How `boldray batch` hands its runs out: to the one process, or over MPI ranks (rank 0 reads
// the dataset, gives a run to whichever rank asks next, collects the records and writes the
// report; it renders runs too between its messages).

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "boldray/batch/bids_dataset.h"
#include "boldray/batch/run_job.h"

namespace boldray::cli {

/// Renders run `index` of the plan; returns its outcome. Called on any rank.
using RenderRun = std::function<batch::RunOutcome(const batch::BidsRun&)>;
/// Told of each finished run (on rank 0 only, one call at a time): its index, outcome,
/// seconds and the rank that made it.
using RunFinished = std::function<void(std::size_t, const batch::RunOutcome&, double, int)>;

/// The MPI job this process belongs to, when it was started by mpirun and built with MPI.
class MpiJob {
 public:
  /// Joins the MPI job when this process was launched by mpirun (OpenMPI's or MPICH's
  /// environment); otherwise, or without MPI in the build, does nothing.
  MpiJob();
  ~MpiJob();
  MpiJob(const MpiJob&) = delete;
  MpiJob& operator=(const MpiJob&) = delete;

  bool active() const { return size_ > 1; }
  int rank() const { return rank_; }
  int size() const { return size_; }

  /// Rank 0: hands `runs` out (a failure to scan on rank 0 is given as no runs, so the others
  /// stop), renders some itself and returns every outcome in order. Other ranks: render what
  /// rank 0 hands them until it says stop; return nothing.
  std::vector<batch::RunOutcome> distribute(const std::vector<batch::BidsRun>& runs,
                                            const RenderRun& render, const RunFinished& finished);

 private:
  int rank_ = 0, size_ = 1;
  bool initialized_ = false;
};

/// Every run in this process, in order.
std::vector<batch::RunOutcome> renderAll(const std::vector<batch::BidsRun>& runs,
                                         const RenderRun& render, const RunFinished& finished);

}  // namespace boldray::cli
