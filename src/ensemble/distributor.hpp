// Where an ensemble's runs go (issue 18): all in this process; over the ranks of an MPI job, with
// rank 0 handing them out as ranks ask (dynamic distribution); or only the chunk of one SLURM
// array task.
#pragma once

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "ensemble/plan.hpp"

namespace crackle::ensemble {

/// Hands out the runs of an ensemble. Without MPI: in list order, in this process. Under mpirun
/// (Open MPI; found by OMPI_COMM_WORLD_SIZE, or PMIX_RANK / PMI_RANK of another launcher), rank 0
/// owns the list and answers the other ranks' requests for the next run (a rank asks when one of
/// its -j slots is free); every rank runs its runs as child processes, as without MPI, and sends
/// rank 0 their outcomes at the end. Rank 0 writes the manifest and the reports.
class Distributor {
 public:
  Distributor();  ///< MPI_Init when launched by mpirun
  ~Distributor();  ///< MPI_Finalize
  Distributor(const Distributor&) = delete;
  Distributor& operator=(const Distributor&) = delete;

  [[nodiscard]] bool mpi() const { return active_ && size_ > 1; }
  /// A SLURM array task: only the runs with index % tasks == task.
  void chunk(unsigned task, unsigned tasks) {
    task_ = task;
    tasks_ = tasks;
  }
  [[nodiscard]] bool in_chunk(std::size_t k) const { return tasks_ == 0 || k % tasks_ == task_; }
  [[nodiscard]] bool root() const { return rank_ == 0; }
  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  /// Ranks on this node (they share its cores).
  [[nodiscard]] unsigned local_size() const { return static_cast<unsigned>(local_size_ > 1 ? local_size_ : 1); }

  /// Rank 0 tells the others whether the ensemble starts (false: a bad scene or manifest).
  bool agree(bool ok);
  /// The index of the next pending run, or none. Rank 0 (and a process without MPI) takes it from
  /// the list; the others ask rank 0.
  std::optional<std::size_t> claim(std::vector<Run>& runs, std::size_t& next);
  /// Rank 0: answers the requests that are waiting (none when `stopping`: every answer is "no more").
  void serve(std::vector<Run>& runs, std::size_t& next, bool stopping);
  [[nodiscard]] bool others_done() const { return !mpi() || !root() || left_ == size_ - 1; }
  /// A rank other than 0: no more requests; then its runs' outcomes to rank 0.
  void finish(const std::vector<Run>& runs, const std::vector<std::size_t>& mine);
  /// Rank 0: the other ranks' outcomes into the list; returns how many of them ended and failed.
  std::pair<std::size_t, std::size_t> collect(std::vector<Run>& runs);
  /// Every rank exits with rank 0's code.
  int exit_code(int code);

 private:
  static constexpr int kAsk = 11, kGive = 12, kResult = 13;
  std::optional<std::size_t> take(std::vector<Run>& runs, std::size_t& next) const;
  bool active_ = false;
  unsigned task_ = 0, tasks_ = 0;
  int rank_ = 0, size_ = 1, local_size_ = 1;
  int left_ = 0;
};

}  // namespace crackle::ensemble
