#include "ensemble/distributor.hpp"

#include <cstdlib>

// The C API only (Open MPI's mpi.h would pull in its deprecated C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

namespace crackle::ensemble {

Distributor::Distributor() {
  const bool launched = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_RANK");
  if (!launched) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &local);
  MPI_Comm_size(local, &local_size_);
  MPI_Comm_free(&local);
  active_ = true;
}

Distributor::~Distributor() {
  if (active_) MPI_Finalize();
}

bool Distributor::agree(bool ok) {
  if (!mpi()) return ok;
  int v = ok ? 1 : 0;
  MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return v != 0;
}

std::optional<std::size_t> Distributor::claim(std::vector<Run>& runs, std::size_t& next) {
  if (!mpi() || root()) return take(runs, next);
  int ask = 0;
  MPI_Send(&ask, 1, MPI_INT, 0, kAsk, MPI_COMM_WORLD);
  long long idx = -1;
  MPI_Recv(&idx, 1, MPI_LONG_LONG, 0, kGive, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  if (idx < 0) return std::nullopt;
  runs[static_cast<std::size_t>(idx)].status = Run::Status::running;
  return static_cast<std::size_t>(idx);
}

void Distributor::serve(std::vector<Run>& runs, std::size_t& next, bool stopping) {
  if (!mpi() || !root()) return;
  int flag = 1;
  while (true) {
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, kAsk, MPI_COMM_WORLD, &flag, &st);
    if (!flag) return;
    int msg = 0;
    MPI_Recv(&msg, 1, MPI_INT, st.MPI_SOURCE, kAsk, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (msg == 1) {  // that rank has finished
      ++left_;
      continue;
    }
    const auto got = stopping ? std::nullopt : take(runs, next);
    const long long idx = got ? static_cast<long long>(*got) : -1;
    MPI_Send(&idx, 1, MPI_LONG_LONG, st.MPI_SOURCE, kGive, MPI_COMM_WORLD);
  }
}

void Distributor::finish(const std::vector<Run>& runs, const std::vector<std::size_t>& mine) {
  if (!mpi() || root()) return;
  int bye = 1;
  MPI_Send(&bye, 1, MPI_INT, 0, kAsk, MPI_COMM_WORLD);
  std::vector<double> out;
  for (const auto k : mine)
    out.insert(out.end(), {static_cast<double>(k), static_cast<double>(static_cast<int>(runs[k].status)),
                           static_cast<double>(runs[k].exit_code), runs[k].wall_s});
  MPI_Send(out.data(), static_cast<int>(out.size()), MPI_DOUBLE, 0, kResult, MPI_COMM_WORLD);
}

std::pair<std::size_t, std::size_t> Distributor::collect(std::vector<Run>& runs) {
  std::size_t ended = 0, failed = 0;
  if (!mpi() || !root()) return {0, 0};
  for (int r = 1; r < size_; ++r) {
    MPI_Status st;
    MPI_Probe(MPI_ANY_SOURCE, kResult, MPI_COMM_WORLD, &st);
    int n = 0;
    MPI_Get_count(&st, MPI_DOUBLE, &n);
    std::vector<double> in(static_cast<std::size_t>(n));
    MPI_Recv(in.data(), n, MPI_DOUBLE, st.MPI_SOURCE, kResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    for (std::size_t k = 0; k + 3 < in.size(); k += 4) {
      auto& run = runs[static_cast<std::size_t>(in[k])];
      run.status = static_cast<Run::Status>(static_cast<int>(in[k + 1]));
      run.exit_code = static_cast<int>(in[k + 2]);
      run.wall_s = in[k + 3];
      run.rank = st.MPI_SOURCE;
      if (run.status == Run::Status::done || run.status == Run::Status::failed) ++ended;
      if (run.status == Run::Status::failed) ++failed;
    }
  }
  // Runs handed out whose rank sent no outcome for them cannot be: every rank reports all it took.
  return {ended, failed};
}

int Distributor::exit_code(int code) {
  if (!mpi()) return code;
  MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return code;
}

std::optional<std::size_t> Distributor::take(std::vector<Run>& runs, std::size_t& next) const {
  while (next < runs.size() && (runs[next].status != Run::Status::pending || !in_chunk(next))) ++next;
  if (next >= runs.size()) return std::nullopt;
  runs[next].status = Run::Status::running;  // taken: its outcome is set when it ends
  return next++;
}

}  // namespace crackle::ensemble
