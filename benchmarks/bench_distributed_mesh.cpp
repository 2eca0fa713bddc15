// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Benchmark of meshing on MPI ranks (mesh_distributed): the unit square at uniform h,
// the same number of triangles per rank whatever the number of ranks (weak scaling).
// Run under mpirun; rank 0 prints one line of key=value pairs: the slowest rank's
// times (boundary and cuts, its parts, the join, the fully distributed triangulation),
// the largest and smallest share, every rank's peak memory (getrusage, the largest)
// and the words it sent in the join. benchmarks/mpi_weak_scaling.py runs it for 1, 2,
// 4 ranks and prints the table.
//
// With --whole, the way there was before: every rank makes the whole mesh (generate)
// and to_distributed(mesh) partitions it with METIS and keeps its part.
//
// Usage: mpirun -np R bench_distributed_mesh [--per-rank N] [--parts-per-rank K] [--threads T] [--whole]

#include <afd/domain/geometry.h>
#include <afd/mesher.h>
#include <afd/sizing/size_field.h>
#include <afd/solver_bridge/distributed.h>

#include <deal.II/base/mpi.h>

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace
{
  double seconds_since(std::chrono::steady_clock::time_point t0)
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  double peak_rss_bytes()
  {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) * 1024.0;
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const MPI_Comm                           comm = MPI_COMM_WORLD;
  const unsigned                           rank = dealii::Utilities::MPI::this_mpi_process(comm),
                 n                              = dealii::Utilities::MPI::n_mpi_processes(comm);
  double   per_rank = 1e6, parts_per_rank = 2;
  unsigned threads = 1;
  bool     whole   = false;
  for (int i = 1; i < argc; i += 2)
    {
      const std::string flag = argv[i];
      if (flag == "--whole")
        {
          whole = true;
          --i;
          continue;
        }
      if (i + 1 >= argc)
        {
          if (rank == 0)
            std::fprintf(stderr, "%s needs a value\n", argv[i]);
          return 2;
        }
      if (flag == "--per-rank")
        per_rank = std::atof(argv[i + 1]);
      else if (flag == "--parts-per-rank")
        parts_per_rank = std::atof(argv[i + 1]);
      else if (flag == "--threads")
        threads = static_cast<unsigned>(std::atoi(argv[i + 1]));
      else
        {
          if (rank == 0)
            std::fprintf(stderr, "unknown flag %s\n", argv[i]);
          return 2;
        }
    }
  if (!(per_rank >= 1e3) || !(parts_per_rank >= 1))
    {
      if (rank == 0)
        std::fprintf(stderr, "--per-rank must be at least 1000 and --parts-per-rank at least 1\n");
      return 2;
    }
  afd::DomainBuilder b("unit square");
  b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, afd::LoopKind::region, 1);
  afd::MeshOptions o;
  o.threads = threads;
  // Just below per_rank / parts_per_rank, so that the expected count (within a few
  // per cent of the target) makes parts_per_rank parts per rank, not one fewer.
  o.part_triangles = 0.97 * per_rank / parts_per_rank;
  // Equilateral triangles of edge h have area √3/4 h².
  const double                total = per_rank * n;
  const afd::UniformSizeField h(std::sqrt(4.0 / (std::sqrt(3.0) * total)));
  const afd::Mesher           mesher(b.build(), o);

  MPI_Barrier(comm);
  const auto                                           t0 = std::chrono::steady_clock::now();
  dealii::parallel::fullydistributed::Triangulation<2> tria(comm);
  afd::MeshShare                                       share;
  double                                               t_mesh = 0;
  if (whole)
    {
      afd::MeshResult r = mesher.generate(h);
      t_mesh            = seconds_since(t0);
      afd::to_distributed(r.mesh, tria);
      share.n_parts            = r.partition.parts;
      share.n_global_triangles = r.mesh.n_triangles();
      share.n_owned_triangles  = tria.n_locally_owned_active_cells();
      share.parts_seconds      = t_mesh;
    }
  else
    {
      afd::MpiMeshComm mesh_comm(comm);
      share  = mesher.generate_share(h, mesh_comm);
      t_mesh = seconds_since(t0);
      afd::to_distributed(share, tria);
    }
  const double t_total = seconds_since(t0);
  const double t_tria  = t_total - t_mesh;

  using dealii::Utilities::MPI::max;
  using dealii::Utilities::MPI::min;
  const double owned = double(share.n_owned_triangles);
  const double words = double(share.words_sent);
  const double rss   = peak_rss_bytes();
  const double out[] = {max(t_total, comm),
                        max(share.setup_seconds, comm),
                        max(share.parts_seconds, comm),
                        max(share.join_seconds, comm),
                        max(t_tria, comm),
                        min(owned, comm),
                        max(owned, comm),
                        max(rss, comm),
                        max(rss / owned, comm),
                        max(words, comm),
                        double(share.n_parts),
                        double(share.n_global_triangles),
                        double(tria.n_global_active_cells())};
  if (rank == 0)
    std::printf(
        "mode=%s ranks=%u triangles=%.0f cells=%.0f parts=%.0f total_s=%.3f setup_s=%.3f parts_s=%.3f "
        "join_s=%.3f tria_s=%.3f own_min=%.0f own_max=%.0f peak_rss_mb=%.1f bytes_per_owned=%.1f "
        "sent_mwords=%.3f\n",
        whole ? "whole" : "share", n, out[11], out[12], out[10], out[0], out[1], out[2], out[3], out[4],
        out[5], out[6], out[7] / 1048576.0, out[8], out[9] / 1e6);
  return out[11] == out[12] ? 0 : 1;
}
