// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of meshing by several processes (Mesher::generate_share, pipeline/share.cpp),
// with the processes simulated by threads that talk through a MeshComm of shared
// memory: each process's share is the serial mesh's (the same triangles, vertices,
// coordinates bit for bit, global ids, boundary edges and input vertices), every triangle
// is owned by exactly one process, and the ghost layer is exactly the other processes'
// triangles that share a vertex with the owned ones. The serial meshes go through the
// invariant checker. The MPI version of the same is solver_bridge/tests/test_distributed.cpp.
#include <afd/core/errors.h>
#include <afd/mesher.h>

#include <gtest/gtest.h>
#include <support/test_util.h>

#include <cmath>
#include <condition_variable>
#include <exception>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

namespace afd
{
  namespace
  {
    /// What a process waiting in a collective throws when another one failed.
    struct Aborted : Error
    {
      Aborted()
          : Error("another process failed")
      {
      }
    };

    /// The processes' meeting point: collectives by a generation barrier. A process
    /// that fails aborts the others' waits (they throw), so a failing test never hangs.
    struct Hub
    {
      explicit Hub(unsigned n)
          : n(n)
          , slots(n)
          , mail(n)
      {
      }
      unsigned                                                    n;
      std::mutex                                                  mutex;
      std::condition_variable                                     cv;
      unsigned                                                    arrived    = 0;
      std::uint64_t                                               generation = 0;
      bool                                                        aborted    = false;
      std::vector<std::vector<std::uint64_t>>                     slots;
      std::vector<std::map<unsigned, std::vector<std::uint64_t>>> mail;

      void barrier(std::unique_lock<std::mutex> &lock)
      {
        const std::uint64_t g = generation;
        if (++arrived == n)
          {
            arrived = 0;
            ++generation;
            cv.notify_all();
          }
        else
          cv.wait(lock, [&] { return generation != g || aborted; });
        if (aborted)
          throw Aborted();
      }
      void abort()
      {
        const std::lock_guard<std::mutex> lock(mutex);
        aborted = true;
        cv.notify_all();
      }
    };

    class ThreadComm : public MeshComm
    {
    public:
      ThreadComm(Hub &hub, unsigned rank)
          : hub_(hub)
          , rank_(rank)
      {
      }
      unsigned                                rank() const override { return rank_; }
      unsigned                                size() const override { return hub_.n; }
      std::vector<std::vector<std::uint64_t>> all_gather(const std::vector<std::uint64_t> &local) override
      {
        std::unique_lock<std::mutex> lock(hub_.mutex);
        hub_.slots[rank_] = local;
        hub_.barrier(lock);
        std::vector<std::vector<std::uint64_t>> all = hub_.slots;
        hub_.barrier(lock);
        return all;
      }
      std::map<unsigned, std::vector<std::uint64_t>>
      exchange(const std::map<unsigned, std::vector<std::uint64_t>> &out) override
      {
        std::unique_lock<std::mutex> lock(hub_.mutex);
        for (const auto &[q, w] : out)
          hub_.mail.at(q)[rank_] = w;
        hub_.barrier(lock);
        std::map<unsigned, std::vector<std::uint64_t>> in = std::move(hub_.mail[rank_]);
        hub_.mail[rank_].clear();
        hub_.barrier(lock);
        return in;
      }

    private:
      Hub     &hub_;
      unsigned rank_;
    };

    /// Every process's share (rank order), each computed on its own thread.
    std::vector<MeshShare> shares(const Mesher &mesher, const SizeField &size, unsigned n)
    {
      Hub                             hub(n);
      std::vector<MeshShare>          out(n);
      std::vector<std::exception_ptr> errors(n);
      std::vector<std::thread>        pool;
      for (unsigned r = 0; r < n; ++r)
        pool.emplace_back([&, r] {
          try
            {
              ThreadComm comm(hub, r);
              out[r] = mesher.generate_share(size, comm);
            }
          catch (...)
            {
              errors[r] = std::current_exception();
              hub.abort();
            }
        });
      for (std::thread &t : pool)
        t.join();
      // A process's own failure first, then one that only saw another's.
      for (const bool own : {true, false})
        for (const std::exception_ptr &e : errors)
          if (e)
            try
              {
                std::rethrow_exception(e);
              }
            catch (const Aborted &)
              {
                if (!own)
                  throw;
              }
      return out;
    }

    /// Each share against the serial mesh: its triangles and vertices are the serial
    /// ones, every triangle is owned once, the ghosts are exactly the neighbours by
    /// vertex of the owned triangles.
    void expect_shares_of(const Mesh &serial, const std::vector<MeshShare> &all)
    {
      const std::size_t                                             nt = serial.n_triangles();
      std::vector<unsigned>                                         owner(nt, ~0u);
      std::map<std::pair<VertexId, VertexId>, const BoundaryEdge *> serial_edge;
      for (const BoundaryEdge &e : serial.boundary_edges)
        serial_edge[{e.a, e.b}] = &e;
      for (unsigned r = 0; r < all.size(); ++r)
        {
          const MeshShare &s = all[r];
          ASSERT_FALSE(s.whole);
          ASSERT_EQ(s.n_global_triangles, nt);
          ASSERT_EQ(s.n_global_vertices, serial.n_vertices());
          ASSERT_EQ(s.global_triangle.size(), s.mesh.n_triangles());
          ASSERT_EQ(s.global_vertex.size(), s.mesh.n_vertices());
          ASSERT_EQ(s.owner.size(), s.mesh.n_triangles());
          for (std::size_t v = 0; v < s.mesh.n_vertices(); ++v)
            {
              const std::uint64_t g = s.global_vertex[v];
              ASSERT_LT(g, serial.n_vertices());
              ASSERT_EQ(s.mesh.points[v].x, serial.points[g].x) << "process " << r << " vertex " << g;
              ASSERT_EQ(s.mesh.points[v].y, serial.points[g].y) << "process " << r << " vertex " << g;
              EXPECT_EQ(s.mesh.vertex_flags[v], serial.vertex_flags[g]);
              if (!serial.vertex_curve.empty())
                {
                  EXPECT_EQ(s.mesh.vertex_curve.at(v), serial.vertex_curve[g]);
                }
            }
          for (std::size_t t = 0; t < s.mesh.n_triangles(); ++t)
            {
              const std::uint64_t g = s.global_triangle[t];
              ASSERT_LT(g, nt);
              for (int k = 0; k < 3; ++k)
                ASSERT_EQ(s.global_vertex[s.mesh.triangles[3 * t + k]], serial.triangles[3 * g + k])
                    << "process " << r << " triangle " << g;
              EXPECT_EQ(s.mesh.triangle_region[t], serial.triangle_region[g]);
              if (s.owner[t] == r)
                {
                  EXPECT_EQ(owner[g], ~0u) << "triangle " << g << " owned twice";
                  owner[g] = r;
                }
            }
          // Every boundary edge of the share's triangles is there (also those an edge
          // flip across a cut moved into another process's triangle).
          std::set<std::pair<std::uint64_t, std::uint64_t>> share_edges;
          for (const BoundaryEdge &e : s.mesh.boundary_edges)
            share_edges.emplace(s.global_vertex[e.a], s.global_vertex[e.b]);
          for (std::size_t t = 0; t < s.mesh.n_triangles(); ++t)
            for (int k = 0; k < 3; ++k)
              {
                const std::uint64_t a = s.global_vertex[s.mesh.triangles[3 * t + k]],
                                    b = s.global_vertex[s.mesh.triangles[3 * t + (k + 1) % 3]];
                for (const auto &[x, y] : {std::make_pair(a, b), std::make_pair(b, a)})
                  if (serial_edge.count({VertexId(x), VertexId(y)}))
                    {
                      EXPECT_TRUE(share_edges.count({x, y}))
                          << "process " << r << ": boundary edge " << x << "-" << y << " missing";
                    }
              }
          for (const BoundaryEdge &e : s.mesh.boundary_edges)
            {
              const auto it =
                  serial_edge.find({VertexId(s.global_vertex[e.a]), VertexId(s.global_vertex[e.b])});
              ASSERT_NE(it, serial_edge.end())
                  << "process " << r << ": a boundary edge the serial mesh lacks";
              EXPECT_EQ(e.segment, it->second->segment);
              EXPECT_EQ(e.marker, it->second->marker);
            }
          for (std::size_t i = 0; i < s.mesh.input_vertex.size(); ++i)
            if (s.mesh.input_vertex[i] != invalid_index)
              {
                EXPECT_EQ(s.global_vertex[s.mesh.input_vertex[i]], serial.input_vertex.at(i));
              }
        }
      for (std::size_t g = 0; g < nt; ++g)
        ASSERT_NE(owner[g], ~0u) << "triangle " << g << " owned by no process";
      // The ghosts: exactly the triangles of others at a vertex of an owned one.
      for (unsigned r = 0; r < all.size(); ++r)
        {
          const MeshShare  &s = all[r];
          std::vector<char> at_own(serial.n_vertices(), 0);
          for (std::size_t g = 0; g < nt; ++g)
            if (owner[g] == r)
              for (int k = 0; k < 3; ++k)
                at_own[serial.triangles[3 * g + k]] = 1;
          std::set<std::uint64_t> expected, got;
          for (std::size_t g = 0; g < nt; ++g)
            if (owner[g] != r && (at_own[serial.triangles[3 * g]] || at_own[serial.triangles[3 * g + 1]] ||
                                  at_own[serial.triangles[3 * g + 2]]))
              expected.insert(g);
          for (std::size_t t = 0; t < s.mesh.n_triangles(); ++t)
            if (s.owner[t] != r)
              {
                got.insert(s.global_triangle[t]);
                EXPECT_EQ(s.owner[t], owner[s.global_triangle[t]]);
              }
          EXPECT_EQ(got, expected) << "process " << r << ": " << got.size() << " ghosts, " << expected.size()
                                   << " expected";
          EXPECT_EQ(s.n_owned_triangles + got.size(), s.mesh.n_triangles());
        }
    }

    std::vector<Point> rectangle(double x0, double y0, double x1, double y1)
    {
      return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    }

    /// A width × 1 rectangle meshed in parts of about `part_triangles` triangles.
    Mesher rectangle_mesher(double width, double part_triangles, unsigned threads)
    {
      DomainBuilder b("rectangle");
      b.add_loop(rectangle(0, 0, width, 1), LoopKind::region, 1);
      MeshOptions o;
      o.part_triangles = part_triangles;
      o.threads        = threads;
      return Mesher(b.build(), o);
    }

    /// Two layers (an interface that bends), a circular hole in the lower one, a
    /// square hole in the upper one, markers on the outer sides: cuts cross the interface, the hole and
    /// curved segments.
    Domain layered_section()
    {
      DomainBuilder b("layered section");
      b.add_loop({{0, 0}, {4, 0}, {4, 0.55}, {2, 0.5}, {0, 0.55}}, LoopKind::region, 1, {1, 2, 0, 0, 3});
      b.add_loop({{0, 0.55}, {2, 0.5}, {4, 0.55}, {4, 1.2}, {0, 1.2}}, LoopKind::region, 2, {0, 0, 2, 4, 3});
      const Point              c{1.3, 0.25};
      const Point              quarter[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
      std::vector<CurvedPiece> pieces(4);
      const double             radius = 0.15;
      for (int k = 0; k < 4; ++k)
        pieces[k].start = c + radius * quarter[k];
      for (int k = 0; k < 4; ++k)
        pieces[k].curve = {Curve::arc(pieces[k].start, pieces[(k + 1) % 4].start, c, true)};
      b.add_curved_loop(pieces, LoopKind::hole, 5);
      b.add_loop(rectangle(2.7, 0.7, 2.95, 0.95), LoopKind::hole, 6);
      return b.build();
    }
  } // namespace

  TEST(Share, UnitSquareOnOneToFourProcessesIsTheSerialMesh)
  {
    const Mesher           mesher = rectangle_mesher(1, 2000, 1);
    const UniformSizeField h(0.01);
    const MeshResult       serial = mesher.generate(h);
    test::expect_valid(serial.mesh, mesher.domain());
    ASSERT_GE(serial.partition.parts, 8u);
    for (const unsigned n : {1u, 2u, 3u, 4u})
      {
        SCOPED_TRACE("processes: " + std::to_string(n));
        const std::vector<MeshShare> all = shares(mesher, h, n);
        expect_shares_of(serial.mesh, all);
        std::size_t parts = 0, owned = 0;
        for (const MeshShare &s : all)
          {
            EXPECT_GE(s.last_part, s.first_part + 1);
            parts += s.last_part - s.first_part;
            owned += s.n_owned_triangles;
            if (n > 1)
              {
                EXPECT_GT(s.n_bands, 0u);
                EXPECT_GT(s.words_sent, 0u);
                // About an equal share each (contiguous blocks of parts).
                EXPECT_LT(double(s.n_owned_triangles), 1.6 * double(serial.mesh.n_triangles()) / n);
              }
          }
        EXPECT_EQ(parts, serial.partition.parts);
        EXPECT_EQ(owned, serial.mesh.n_triangles());
      }
  }

  TEST(Share, LayersHolesCurvesAndMarkersOnSeveralProcessesAreTheSerialMesh)
  {
    MeshOptions o;
    o.part_triangles = 3000;
    o.threads        = 2;
    const Mesher mesher(layered_section(), o);
    // Graded: finer towards the round hole.
    const DensitySizeField h({{{1.3, 0.25}, 0.006, 0.0},
                              {{2.0, 1.2}, 0.004, 0.0},
                              {{4, 1.2}, 0.04, 0.0},
                              {{0, 0}, 0.03, 0.0},
                              {{3.5, 0}, 0.005, 0.0},
                              {{2.5, 0.6}, 0.05, 0.0}});
    const MeshResult       serial = mesher.generate(h);
    test::expect_valid(serial.mesh, mesher.domain());
    ASSERT_GE(serial.partition.parts, 4u);
    ASSERT_FALSE(serial.mesh.vertex_curve.empty());
    for (const unsigned n : {2u, 3u, 4u})
      {
        SCOPED_TRACE("processes: " + std::to_string(n));
        expect_shares_of(serial.mesh, shares(mesher, h, n));
      }
  }

  TEST(Share, SizesThatChangeFastAcrossTheCutsAreTheSerialMesh)
  {
    // Sizes from 0.004 to 0.02 at random on a grid of 60 x 60 cells (a noise, with
    // jumps between cells): the smoothing across the cuts flips edges there, some
    // across a cut, so that processes' triangles take nodes of their neighbours'.
    class Noise : public SizeField
    {
    public:
      double h(Point p) const override
      {
        const double n =
            std::sin(12.9898 * std::floor(p.x * 60) + 78.233 * std::floor(p.y * 60)) * 43758.5453;
        return 0.004 + 0.016 * (n - std::floor(n));
      }
      double h_min() const override { return 0.004; }
      double h_max() const override { return 0.02; }
      bool   thread_safe() const override { return true; }
    };
    const Mesher     mesher = rectangle_mesher(1.5, 4000, 2);
    const Noise      h;
    const MeshResult serial = mesher.generate(h);
    test::expect_valid(serial.mesh, mesher.domain());
    ASSERT_GE(serial.partition.parts, 6u);
    for (const unsigned n : {2u, 4u})
      {
        SCOPED_TRACE("processes: " + std::to_string(n));
        const std::vector<MeshShare> all = shares(mesher, h, n);
        expect_shares_of(serial.mesh, all);
        std::size_t taken = 0;
        for (const MeshShare &s : all)
          taken += s.n_taken_vertices;
        EXPECT_GT(taken, 0u) << "no edge flipped across a cut: the test lost its point";
      }
  }

  TEST(Share, ACutThatEndsAtBoundaryCornersIsTheSerialMesh)
  {
    // A saw-tooth top and bottom (tips of 64°, teeth about h wide): every boundary node is an input
    // corner, so the cuts end at corners (a crossing snaps to the nearer end of the edge
    // it crosses), half of them convex, where the smoothing across a cut can flip two
    // boundary edges into one triangle.
    std::vector<Point> outline;
    const int          teeth = 120;
    for (int i = 0; i <= teeth; ++i)
      outline.push_back({3.0 * i / teeth, i % 2 ? -0.04 : 0.0});
    for (int i = teeth; i >= 0; --i)
      outline.push_back({3.0 * i / teeth, i % 2 ? 1.04 : 1.0});
    DomainBuilder b("saw");
    b.add_loop(outline, LoopKind::region, 1);
    MeshOptions o;
    o.part_triangles = 1500;
    o.threads        = 1;
    const Mesher           mesher(b.build(), o);
    const UniformSizeField h(0.025);
    const MeshResult       serial = mesher.generate(h);
    test::expect_valid(serial.mesh, mesher.domain());
    ASSERT_GE(serial.partition.parts, 4u);
    for (const unsigned n : {2u, 3u})
      {
        SCOPED_TRACE("processes: " + std::to_string(n));
        expect_shares_of(serial.mesh, shares(mesher, h, n));
      }
  }

  namespace
  {
    thread_local unsigned process_of_thread = 0;
  } // namespace

  TEST(Share, AProcessThatFailsMakesEveryProcessFailNoneWaits)
  {
    // Process 1 is stopped by its progress callback once it has meshed a part (as
    // Ctrl-C stops a Python caller); no abort of the meeting point here: a process left
    // waiting would hang the test.
    DomainBuilder b("square");
    b.add_loop(rectangle(0, 0, 1, 1), LoopKind::region, 1);
    MeshOptions o;
    o.part_triangles = 2000;
    o.threads        = 1;
    o.progress       = [](const std::string &stage, double fraction) {
      if (process_of_thread == 1 && stage == "parts" && fraction > 0)
        throw Error("stopped on process 1 in its parts");
    };
    const Mesher                    mesher(b.build(), o);
    const UniformSizeField          h(0.01);
    Hub                             hub(2);
    std::vector<std::exception_ptr> errors(2);
    std::vector<std::thread>        pool;
    for (unsigned r = 0; r < 2; ++r)
      pool.emplace_back([&, r] {
        process_of_thread = r;
        try
          {
            ThreadComm comm(hub, r);
            mesher.generate_share(h, comm);
          }
        catch (...)
          {
            errors[r] = std::current_exception();
          }
      });
    for (std::thread &t : pool)
      t.join();
    ASSERT_TRUE(errors[0]) << "process 0 did not fail";
    ASSERT_TRUE(errors[1]) << "process 1 did not fail";
    test::expect_rejected([&] { std::rethrow_exception(errors[0]); }, typeid(Error),
                          {"process 1 failed meshing its parts"});
    test::expect_rejected([&] { std::rethrow_exception(errors[1]); }, typeid(Error),
                          {"stopped on process 1 in its parts"});
  }

  TEST(Share, ASmallDomainIsMeshedWholeByEveryProcess)
  {
    DomainBuilder b("square");
    b.add_loop(rectangle(0, 0, 1, 1), LoopKind::region, 1);
    const Mesher           mesher(b.build());
    const UniformSizeField h(0.05);
    const MeshResult       serial = mesher.generate(h);
    test::expect_valid(serial.mesh, mesher.domain());
    for (const MeshShare &s : shares(mesher, h, 3))
      {
        EXPECT_TRUE(s.whole);
        EXPECT_TRUE(s.owner.empty());
        EXPECT_EQ(s.mesh.triangles, serial.mesh.triangles);
        EXPECT_EQ(s.n_global_triangles, serial.mesh.n_triangles());
      }
  }

  TEST(Share, QuadsAndProcessesThatDisagreeAreErrors)
  {
    DomainBuilder b("square");
    b.add_loop(rectangle(0, 0, 1, 1), LoopKind::region, 1);
    MeshOptions o;
    o.part_triangles = 2000;
    o.quads.kind     = ElementKind::quads;
    {
      const Mesher mesher(b.build(), o);
      test::expect_rejected([&] { shares(mesher, UniformSizeField(0.01), 2); }, typeid(OptionError),
                            {"triangles only", "quadrilaterals"});
    }
    // Two processes given different sizes cut the domain differently: both say so.
    o.quads = {};
    const Mesher                    mesher(b.build(), o);
    Hub                             hub(2);
    std::vector<std::exception_ptr> errors(2);
    std::vector<std::thread>        pool;
    for (unsigned r = 0; r < 2; ++r)
      pool.emplace_back([&, r] {
        try
          {
            ThreadComm comm(hub, r);
            mesher.generate_share(UniformSizeField(r == 0 ? 0.01 : 0.012), comm);
          }
        catch (...)
          {
            errors[r] = std::current_exception();
          }
      });
    for (std::thread &t : pool)
      t.join();
    for (unsigned r = 0; r < 2; ++r)
      {
        ASSERT_TRUE(errors[r]) << "process " << r << " did not fail";
        test::expect_rejected([&] { std::rethrow_exception(errors[r]); }, typeid(Error),
                              {"cut the domain differently"});
      }
  }
} // namespace afd
