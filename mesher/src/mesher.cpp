/// @file mesher.cpp
/// The pipeline of the paper's Figure 1, stage by stage, with timing and progress.

#include <afd/boundary_nodes.h>
#include <afd/boundary_size.h>
#include <afd/errors.h>
#include <afd/interior_front.h>
#include <afd/mesher.h>
#include <afd/predicates.h>
#include <afd/triangulation.h>
#include <afd/validate.h>

#include <algorithm>
#include <chrono>
#include <limits>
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
    bool inside_loop(const Domain &d, const Loop &loop, Point p, const std::vector<Point> *polygon = nullptr)
    {
      bool        inside = false;
      const auto &v      = loop.vertices;
      // Curved domains: the loop as the chords of its boundary nodes (loop_node_polygon).
      const std::size_t n = polygon ? polygon->size() : v.size();
      for (std::size_t i = 0, j = n - 1; i < n; j = i++)
        {
          Point a = polygon ? (*polygon)[j] : d.points[v[j]], b = polygon ? (*polygon)[i] : d.points[v[i]];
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
    int region_by_loops(const Domain &d, const std::vector<double> &loop_area, Point p,
                        const std::vector<std::vector<Point>> &polygons)
    {
      int    best      = -1;
      double best_area = 0.0;
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        if ((best < 0 || loop_area[l] < best_area) &&
            inside_loop(d, d.loops[l], p, polygons.empty() ? nullptr : &polygons[l]))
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
    void classify(const Domain &d, const BoundaryNodes &bn, Triangulation &cdt)
    {
      std::vector<std::vector<Point>> polygons;
      if (!d.curves.empty())
        for (std::size_t l = 0; l < d.loops.size(); ++l)
          polygons.push_back(loop_node_polygon(d, bn, l));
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
                  region[c] = region_by_loops(d, loop_area, p, polygons);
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

    /// Smallest angle (radians) of triangle t and the vertex slot k where it is.
    double smallest_angle(const Mesh &m, TriangleId t, int &k_min)
    {
      double best = 10.0;
      for (int k = 0; k < 3; ++k)
        {
          const Point  a = m.vertex(t, k), b = m.vertex(t, (k + 1) % 3), c = m.vertex(t, (k + 2) % 3);
          const Point  u = b - a, v = c - a;
          const double angle = std::atan2(std::abs(cross(u, v)), dot(u, v));
          if (angle < best)
            {
              best  = angle;
              k_min = k;
            }
        }
      return best;
    }

    /// Removes vertices that no element uses (input points of a bare PSLG outside the
    /// meshed part) and renumbers the rest in order.
    void drop_unused_vertices(Mesh &mesh)
    {
      std::vector<VertexId> map(mesh.n_vertices(), invalid_index);
      for (VertexId v : mesh.triangles)
        map[v] = 0;
      VertexId next = 0;
      for (VertexId &m : map)
        if (m == 0)
          m = next++;
      if (next == mesh.n_vertices())
        return;
      for (VertexId v = 0; v < mesh.n_vertices(); ++v)
        if (map[v] != invalid_index)
          {
            mesh.points[map[v]]       = mesh.points[v];
            mesh.vertex_flags[map[v]] = mesh.vertex_flags[v];
          }
      mesh.points.resize(next);
      mesh.vertex_flags.resize(next);
      for (VertexId &v : mesh.triangles)
        v = map[v];
      for (BoundaryEdge &e : mesh.boundary_edges)
        e.a = map[e.a], e.b = map[e.b];
      for (VertexId &v : mesh.input_vertex)
        if (v != invalid_index)
          v = map[v];
    }

    std::size_t count_bad_triangles(const Mesh &m, double min_angle_deg)
    {
      const double limit = min_angle_deg * M_PI / 180.0;
      std::size_t  n     = 0;
      for (TriangleId t = 0; t < m.n_triangles(); ++t)
        {
          int k = 0;
          if (smallest_angle(m, t, k) < limit)
            ++n;
        }
      return n;
    }
  } // namespace

  std::size_t Mesher::remove_bad_nodes(const Mesh &mesh, double min_angle_deg, std::vector<Point> &interior) const
  {
    // A triangle whose smallest angle is below the target has a short edge opposite
    // that angle. If both ends of the edge are free nodes, they merge at its midpoint;
    // if one is, that node goes (it sits too close to the boundary). A triangle of
    // boundary nodes only is left alone: its angle comes from the input (a small
    // input angle or a narrow passage).
    const double              limit = min_angle_deg * M_PI / 180.0;
    const std::size_t         n     = mesh.n_vertices();
    std::vector<std::uint8_t> state(n, 0); // 1 = removed, 2 = moved (fixed this round)
    std::vector<Point>        pos = mesh.points;
    std::size_t               n_changed = 0;
    for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
      {
        int          k = 0;
        const double angle = smallest_angle(mesh, t, k);
        if (angle >= limit)
          continue;
        // The short edge is opposite vertex k: (k+1, k+2).
        const VertexId p = mesh.triangles[3 * t + (k + 1) % 3], q = mesh.triangles[3 * t + (k + 2) % 3];
        const bool     p_free = !(mesh.vertex_flags[p] & vertex_boundary), q_free = !(mesh.vertex_flags[q] & vertex_boundary);
        if (state[p] || state[q])
          continue;
        if (p_free && q_free)
          {
            pos[p]   = 0.5 * (mesh.points[p] + mesh.points[q]);
            state[p] = 2;
            state[q] = 1;
            ++n_changed;
          }
        else if (p_free || q_free)
          {
            state[p_free ? p : q] = 1;
            ++n_changed;
          }
        else
          {
            // Both ends on the boundary: the apex is the free node that is too close
            // to the boundary edge, if it is free.
            const VertexId apex = mesh.triangles[3 * t + k];
            if (!(mesh.vertex_flags[apex] & vertex_boundary) && !state[apex])
              {
                state[apex] = 1;
                ++n_changed;
              }
          }
      }
    interior.clear();
    for (VertexId v = 0; v < n; ++v)
      if (!(mesh.vertex_flags[v] & vertex_boundary) && state[v] != 1)
        interior.push_back(pos[v]);
    return n_changed;
  }

  Mesher::Mesher(Domain domain, MeshOptions options)
    : domain_(std::move(domain))
    , options_(std::move(options))
  {
    ValidationOptions v;
    v.merge_duplicates = options_.merge_duplicates;
    v.tolerance        = options_.duplicate_tolerance;
    v.drop_zero_length = options_.drop_zero_length;
    v.split_on_segment = options_.split_on_segment;
    v.merge_overlaps   = options_.merge_overlaps;
    v.split_crossings  = options_.split_crossings;
    const auto t0 = Clock::now();
    validate_domain(domain_, v, repairs_);
    validation_seconds_ = seconds_since(t0);
    tag_marker_.resize(domain_.segments.size());
    for (std::size_t i = 0; i < domain_.segments.size(); ++i)
      tag_marker_[i] = domain_.segments[i].marker;
  }

  Triangulation Mesher::boundary_triangulation(const BoundaryNodes &bn, std::vector<VertexId> &ids) const
  {
    BoundingBox box;
    for (const Point &p : bn.points)
      box.add(p);
    Triangulation cdt(box, bn.points.size());
    ids = cdt.insert_points(bn.points);
    for (const BoundaryNodes::Piece &piece : bn.pieces)
      cdt.insert_constraint(ids[piece.a], ids[piece.b], piece.segment);
    classify(domain_, bn, cdt);
    return cdt;
  }

  MeshResult Mesher::generate(const SizeField &requested) const
  {
    // All-quad meshes: splitting halves every edge, so the triangles are made coarser.
    const ScaledSizeField coarser(requested, options_.quads.triangle_size_factor());
    const SizeField      &size = coarser.factor() != 1.0 ? static_cast<const SizeField &>(coarser) : requested;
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
    // Where the input's own vertices are closer than h, the size follows them.
    const BoundaryGradedSizeField graded(size, bn, options_.front.boundary_growth);
    const SizeField              &h_eff = graded.n_sources() > 0 ? static_cast<const SizeField &>(graded) : size;
    result.times.boundary_nodes = lap();
    result.n_boundary_nodes     = bn.points.size();

    // The constrained triangulation of the boundary nodes gives the regions, the
    // inside test and the initial front.
    progress("boundary triangulation", 0.0);
    std::vector<VertexId> ids;
    Triangulation         cdt = boundary_triangulation(bn, ids);
    result.domain_area        = labelled_area(cdt);
    if (!(result.domain_area > 0.0))
      {
        Location where;
        where.file = domain_.source;
        throw InputError("the input encloses no area to mesh: no closed loop of segments (or every enclosed part "
                         "is a hole); close the outer boundary or give region loops",
                         where);
      }
    result.times.boundary_triangulation = lap();

    if (options_.max_elements > 0)
      {
        const double estimate = estimate_triangles(cdt, h_eff);
        if (estimate > static_cast<double>(options_.max_elements))
          throw BudgetError("the size field asks for about " + std::to_string(static_cast<long long>(estimate)) +
                            " triangles, more than the element budget of " +
                            std::to_string(options_.max_elements) +
                            " (--max-elements); use a larger h or raise the budget");
      }

    // Stage 3 (§3.3): interior nodes by the advancing front, eq. (5).
    progress("interior nodes", 0.0);
    std::vector<Point> interior = generate_interior_nodes(cdt, h_eff, options_.front);
    result.times.interior_nodes = lap();

    // Stages 4 and 6, repeated while elements worse than the angle target remain: the
    // constrained Delaunay triangulation of all nodes (§4), smoothing (§5, eqs.
    // (9)–(11)), then the nodes that make bad elements are merged or removed and the
    // nodes triangulated again. Rebuilding is simpler and as fast as local surgery.
    Mesh        best;
    std::size_t best_bad = std::numeric_limits<std::size_t>::max();
    for (unsigned round = 0;; ++round)
      {
        progress("triangulation", 0.0);
        if (round > 0)
          cdt = boundary_triangulation(bn, ids);
        cdt.insert_points(interior);
        Mesh mesh = cdt.extract(tag_marker_);
        mesh.vertex_flags.assign(mesh.points.size(), 0);
        mesh.input_vertex.resize(domain_.points.size());
        if (!bn.point_curve.empty())
          mesh.vertex_curve.assign(mesh.points.size(), invalid_index);
        for (std::size_t i = 0; i < bn.points.size(); ++i)
          {
            mesh.vertex_flags[ids[i]] |= vertex_boundary;
            if (!bn.point_curve.empty())
              mesh.vertex_curve[ids[i]] = bn.point_curve[i];
            if (i < domain_.points.size())
              {
                mesh.vertex_flags[ids[i]] |= vertex_input;
                mesh.input_vertex[i] = ids[i];
              }
          }
        drop_unused_vertices(mesh);
        result.times.triangulation += lap();

        progress("smoothing", 0.0);
        const SmoothingReport s = smooth(mesh, options_.smoothing);
        result.smoothing.iterations += s.iterations;
        result.smoothing.last_max_move = s.last_max_move;
        result.smoothing.n_flips += s.n_flips;
        result.smoothing.n_rejected += s.n_rejected;
        result.times.smoothing += lap();

        // A round is kept only if it leaves fewer bad elements than the best so far.
        const std::size_t n_bad = count_bad_triangles(mesh, options_.min_angle_deg);
        if (n_bad >= best_bad)
          break;
        best     = std::move(mesh);
        best_bad = n_bad;
        if (n_bad == 0 || round >= options_.improvement_rounds)
          break;
        std::vector<Point> improved;
        const std::size_t  n_changed = remove_bad_nodes(best, options_.min_angle_deg, improved);
        result.times.improvement += lap();
        if (n_changed == 0)
          break;
        result.n_improved_nodes += n_changed;
        interior = std::move(improved);
      }
    result.mesh = std::move(best);
    result.n_interior_nodes = static_cast<std::size_t>(
      std::count_if(result.mesh.vertex_flags.begin(), result.mesh.vertex_flags.end(),
                    [](std::uint8_t f) { return !(f & vertex_boundary); }));

    // Stage 7 (§5, Figure 7): quadrilaterals where the regions ask for them.
    if (options_.quads.any_quads())
      {
        progress("quads", 0.0);
        result.quads       = convert_to_quads(result.mesh, options_.quads);
        result.times.quads = lap();
      }

    // Stage 5 (§5): quality, eqs. (6)–(8), and size conformity.
    progress("quality", 0.0);
    result.quality         = measure_quality(result.mesh);
    result.conformity      = measure_size_conformity(result.mesh, ScaledSizeField(h_eff, 1.0 / coarser.factor()));
    result.times.quality   = lap();
    result.times.total     = seconds_since(t0);
    progress("done", 1.0);
    return result;
  }
} // namespace afd
