/// @file mesher.cpp
/// The pipeline of the paper's Figure 1, stage by stage, with timing and progress.

#include <afd/boundary_nodes.h>
#include <afd/errors.h>
#include <afd/interior_front.h>
#include <afd/mesher.h>
#include <afd/predicates.h>
#include <afd/triangulation.h>
#include <afd/validate.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

namespace afd
{
  namespace
  {
    using Clock = std::chrono::steady_clock;
    double seconds_since(Clock::time_point t0)
    {
      return std::chrono::duration<double>(Clock::now() - t0).count();
    }

    /// Exact crossing-number test (A.2) of p against one loop: the ray to +x counts the
    /// loop edges it crosses; the side of each straddling edge comes from orient2d.
    /// @pre p is not on the loop.
    bool inside_loop(const Domain &d, const Loop &loop, Point p)
    {
      bool        inside = false;
      const auto &v      = loop.vertices;
      for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
        {
          Point a = d.points[v[j]], b = d.points[v[i]];
          if ((a.y > p.y) == (b.y > p.y))
            continue;
          if (a.y > b.y)
            std::swap(a, b);
          // Edge goes upward a → b; p is left of it iff the ray to +x crosses it.
          if (orient2d(a, b, p) > 0)
            inside = !inside;
        }
      return inside;
    }

    /// The region of a point strictly inside one part of the plane cut by the
    /// segments, by FillRule::loops: the innermost loop containing it decides.
    int region_by_loops(const Domain &d, const std::vector<double> &loop_area, Point p)
    {
      int    best      = -1;
      double best_area = 0.0;
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        if ((best < 0 || loop_area[l] < best_area) && inside_loop(d, d.loops[l], p))
          {
            best      = static_cast<int>(l);
            best_area = loop_area[l];
          }
      if (best < 0 || d.loops[best].kind == LoopKind::hole)
        return Triangulation::no_label;
      return d.loops[best].region_id;
    }

    /// Labels every component of the boundary triangulation with its region id (or
    /// no_label outside the domain and in holes).
    void classify(const Domain &d, Triangulation &cdt)
    {
      std::vector<int>   depth;
      std::vector<Index> comp = cdt.components(&depth);
      const std::size_t  n_comp = depth.size();
      std::vector<int>   region(n_comp, Triangulation::no_label);
      std::vector<TriangleId> sample(n_comp, invalid_index);
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        if (cdt.is_live(t) && comp[t] != invalid_index && sample[comp[t]] == invalid_index)
          sample[comp[t]] = t;
      std::vector<double> loop_area(d.loops.size());
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        loop_area[l] = std::abs(d.loop_signed_area(l));

      for (std::size_t c = 0; c < n_comp; ++c)
        {
          if (depth[c] == 0 || sample[c] == invalid_index)
            continue; // connected to the exterior without crossing a segment
          switch (d.fill_rule)
            {
              case FillRule::loops:
                {
                  const TriangleId t = sample[c];
                  const Point      p = (1.0 / 3.0) * (cdt.point(cdt.vertex(t, 0)) + cdt.point(cdt.vertex(t, 1)) +
                                                 cdt.point(cdt.vertex(t, 2)));
                  region[c] = region_by_loops(d, loop_area, p);
                  break;
                }
              case FillRule::even_odd:
                region[c] = depth[c] % 2 == 1 ? 0 : Triangulation::no_label;
                break;
              case FillRule::exterior:
                region[c] = 0;
                break;
            }
        }
      // Seeds override (Triangle's semantics): holes first remove, region seeds label.
      auto seed_component = [&](Point p) -> Index {
        const TriangleId t = cdt.locate(p);
        if (t == invalid_index || !cdt.is_live(t) || cdt.touches_super(t))
          return invalid_index;
        return comp[t];
      };
      for (const Point &p : d.hole_seeds)
        if (const Index c = seed_component(p); c != invalid_index && depth[c] > 0)
          region[c] = Triangulation::no_label;
      for (const RegionSeed &s : d.region_seeds)
        if (const Index c = seed_component(s.point); c != invalid_index && depth[c] > 0)
          region[c] = s.region_id;

      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        if (cdt.is_live(t) && comp[t] != invalid_index)
          cdt.set_label(t, region[comp[t]]);
    }

    double labelled_area(const Triangulation &cdt)
    {
      double area = 0.0;
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        if (cdt.is_live(t) && cdt.label(t) != Triangulation::no_label)
          {
            const Point a = cdt.point(cdt.vertex(t, 0)), b = cdt.point(cdt.vertex(t, 1)),
                        c = cdt.point(cdt.vertex(t, 2));
            area += 0.5 * cross(b - a, c - a);
          }
      return area;
    }

    /// Expected number of triangles for the size field: ∫ dA / (√3/4 h²), sampled at
    /// the centroids of the boundary triangulation's triangles refined 4 times each.
    double estimate_triangles(const Triangulation &cdt, const SizeField &size)
    {
      double n = 0.0;
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        {
          if (!cdt.is_live(t) || cdt.label(t) == Triangulation::no_label)
            continue;
          const Point  a = cdt.point(cdt.vertex(t, 0)), b = cdt.point(cdt.vertex(t, 1)),
                      c = cdt.point(cdt.vertex(t, 2));
          const double area = 0.5 * std::abs(cross(b - a, c - a));
          const Point  ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
          const Point  sub[4] = {(1.0 / 3.0) * (a + ab + ca), (1.0 / 3.0) * (ab + b + bc),
                                (1.0 / 3.0) * (ca + bc + c), (1.0 / 3.0) * (ab + bc + ca)};
          for (const Point &p : sub)
            {
              const double h = size.h(p);
              n += 0.25 * area / (0.4330127018922193 * h * h);
            }
        }
      return n;
    }
  } // namespace

  Mesher::Mesher(Domain domain, MeshOptions options)
    : domain_(std::move(domain))
    , options_(std::move(options))
  {
    ValidationOptions v;
    v.merge_duplicates = options_.merge_duplicates;
    v.tolerance        = options_.duplicate_tolerance;
    const auto t0 = Clock::now();
    validate_domain(domain_, v, repairs_);
    validation_seconds_ = seconds_since(t0);
  }

  MeshResult Mesher::generate(const SizeField &size) const
  {
    MeshResult result;
    result.repairs          = repairs_;
    result.times.validation = validation_seconds_;
    const auto t0   = Clock::now();
    auto       tick = Clock::now();
    auto       lap  = [&]() {
      const double s = seconds_since(tick);
      tick           = Clock::now();
      return s;
    };
    auto progress = [&](const char *stage, double f) {
      if (options_.progress)
        options_.progress(stage, f);
    };

    // Stage 2 (§3.2): boundary nodes, eqs. (3)–(4).
    progress("boundary nodes", 0.0);
    BoundaryNodes bn = place_boundary_nodes(domain_, size);
    result.times.boundary_nodes = lap();
    result.n_boundary_nodes     = bn.points.size();

    // The constrained triangulation of the boundary nodes gives the regions, the
    // inside test and the initial front.
    progress("boundary triangulation", 0.0);
    BoundingBox box;
    for (const Point &p : bn.points)
      box.add(p);
    Triangulation               cdt(box, bn.points.size());
    const std::vector<VertexId> ids = cdt.insert_points(bn.points);
    for (const BoundaryNodes::Piece &piece : bn.pieces)
      cdt.insert_constraint(ids[piece.a], ids[piece.b], piece.segment);
    classify(domain_, cdt);
    result.domain_area                  = labelled_area(cdt);
    result.times.boundary_triangulation = lap();

    if (options_.max_elements > 0)
      {
        const double estimate = estimate_triangles(cdt, size);
        if (estimate > static_cast<double>(options_.max_elements))
          throw BudgetError("the size field asks for about " + std::to_string(static_cast<long long>(estimate)) +
                            " triangles, more than the element budget of " +
                            std::to_string(options_.max_elements) +
                            " (--max-elements); use a larger h or raise the budget");
      }

    // Stage 3 (§3.3): interior nodes by the advancing front, eq. (5).
    progress("interior nodes", 0.0);
    const std::vector<Point> interior = generate_interior_nodes(cdt, size, options_.front);
    result.n_interior_nodes            = interior.size();
    result.times.interior_nodes        = lap();

    // Stage 4 (§4): the constrained Delaunay triangulation of all nodes.
    progress("triangulation", 0.0);
    cdt.insert_points(interior);
    std::vector<int> tag_marker(domain_.segments.size());
    for (std::size_t s = 0; s < domain_.segments.size(); ++s)
      tag_marker[s] = domain_.segments[s].marker;
    result.mesh = cdt.extract(tag_marker);
    Mesh &mesh  = result.mesh;
    mesh.vertex_flags.assign(mesh.points.size(), 0);
    mesh.input_vertex.resize(domain_.points.size());
    for (std::size_t i = 0; i < bn.points.size(); ++i)
      {
        mesh.vertex_flags[ids[i]] |= vertex_boundary;
        if (i < domain_.points.size())
          {
            mesh.vertex_flags[ids[i]] |= vertex_input;
            mesh.input_vertex[i] = ids[i];
          }
      }
    result.times.triangulation = lap();

    // Stage 6 (§5): smoothing, eqs. (9)–(11), with flips between passes.
    progress("smoothing", 0.0);
    result.smoothing       = smooth(mesh, options_.smoothing);
    result.times.smoothing = lap();

    // Stage 5 (§5): quality, eqs. (6)–(8), and size conformity.
    progress("quality", 0.0);
    result.quality         = measure_quality(mesh);
    result.conformity      = measure_size_conformity(mesh, size);
    result.times.quality   = lap();
    result.times.total     = seconds_since(t0);
    progress("done", 1.0);
    return result;
  }
} // namespace afd
