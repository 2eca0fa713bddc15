// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Initial stresses (§7): geostatic stress from the weight of the ground above each
// point, or scattered stresses interpolated as the size field is (§3.1, eq. (1)).
//
// Specificities of this implementation:
// - Geostatic stress from the materials walks the vertical line x = p.x. The edges
//   that matter are those between cells of different regions and the boundary of the
//   mesh, each with the region below and above it; they are bucketed by x. The line is
//   taken infinitesimally right of x (an edge counts when x ∈ [x_left, x_right)), so
//   a line through a vertex crosses each chain of edges once and never runs along a
//   vertical edge; crossings at one height are ordered by slope, the order they have
//   just right of x. Each piece between two crossings then has one region, the one
//   above the lower crossing, and the weights of the pieces are summed exactly.
// - Pore pressure u = γ_w (z_w − z) below the water table z_w(x), total stress with
//   the saturated unit weight below it; σ' = σ + u (compression negative, u positive),
//   σ'_h = K0 σ'_v, σ_h = σ'_h − u.
// - Scattered stresses use NearestPointWeights, the size field's eq. (1).
#include <afd/analysis/analysis.h>
#include <afd/core/errors.h>
#include <afd/core/topology.h>
#include <afd/sizing/size_field.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>

namespace afd
{
  namespace
  {
    std::string number(double x)
    {
      std::ostringstream out;
      out.precision(12);
      out << x;
      return out.str();
    }

    /// The polyline's value just right of x (right) or just left of it: they differ
    /// only at a vertical step (two points at one x).
    double profile_value(const std::vector<Point> &pts, double x, bool right)
    {
      if (pts.size() == 1)
        return pts.front().y;
      if (right ? x < pts.front().x : x <= pts.front().x)
        return pts.front().y;
      if (right ? x >= pts.back().x : x > pts.back().x)
        return pts.back().y;
      // pts[j − 1].x ≤ x < pts[j].x (right), pts[j − 1].x < x ≤ pts[j].x (left).
      const auto it =
          right
              ? std::upper_bound(pts.begin(), pts.end(), x, [](double v, const Point &q) { return v < q.x; })
              : std::lower_bound(pts.begin(), pts.end(), x, [](const Point &q, double v) { return q.x < v; });
      const Point a = *(it - 1), b = *it;
      if (x == a.x)
        return a.y;
      if (x == b.x)
        return b.y;
      return a.y + (x - a.x) * ((b.y - a.y) / (b.x - a.x));
    }

    /// A material's weights and K0, by region.
    struct Weights
    {
      double gamma = 0, gamma_sat = 0, k0 = 1;
    };

    constexpr int void_region = -1; // index into the materials: none (outside the mesh)
  }                                 // namespace

  double Profile::at(double x) const
  {
    return profile_value(points, x, true);
  }
  double Profile::left_of(double x) const
  {
    return profile_value(points, x, false);
  }

  std::array<double, 3> InitialStressSpec::at(Point p) const
  {
    if (kind == Kind::geostatic && from_materials)
      throw ContractError("geostatic stress from the materials needs the mesh: use InitialStressField");
    if (kind == Kind::geostatic)
      {
        double sv = 0.0, k0 = layers.empty() ? 1.0 : layers.back().k0;
        for (std::size_t i = 0; i < layers.size(); ++i)
          {
            const double top = std::min(layers[i].top, surface);
            const double bottom =
                i + 1 < layers.size() ? layers[i + 1].top : -std::numeric_limits<double>::infinity();
            const double lo = std::max(bottom, p.y), hi = top;
            if (hi > lo)
              sv -= layers[i].gamma * (hi - lo);
            if (p.y <= layers[i].top && p.y > bottom)
              k0 = layers[i].k0;
          }
        return {k0 * sv, sv, 0.0};
      }
    if (kind == Kind::points && !points.empty())
      return InitialStressField(*this, Mesh{}, {}).stress(p);
    return {0, 0, 0};
  }

  struct InitialStressField::Impl
  {
    const InitialStressSpec *spec_ = nullptr;
    InitialStressSpec        spec;

    // Scattered points.
    std::unique_ptr<NearestPointWeights> nearest;

    // Geostatic from the materials: edges with a region change across them, left end
    // first, the material index below and above (void_region outside the mesh).
    struct Edge
    {
      Point a, b;
      int   below = void_region, above = void_region;
    };
    std::vector<Weights>            materials;
    std::vector<Edge>               edges;
    std::vector<std::vector<Index>> buckets; // edges whose x-range meets each bucket
    double                          x_lo = 0, x_hi = 0, inv_width = 0;

    struct Crossing
    {
      double y, slope;
      int    below, above;
    };

    /// The crossings of the line just right of x, bottom to top.
    void crossings(double x, std::vector<Crossing> &out) const
    {
      out.clear();
      const auto k = std::size_t(std::clamp((x - x_lo) * inv_width, 0.0, double(buckets.size() - 1)));
      for (Index e : buckets[k])
        {
          const Edge &g = edges[e];
          if (!(g.a.x <= x && x < g.b.x))
            continue;
          const double slope = (g.b.y - g.a.y) / (g.b.x - g.a.x);
          const double y     = x == g.a.x ? g.a.y : g.a.y + (x - g.a.x) * slope;
          out.push_back({y, slope, g.below, g.above});
        }
      std::sort(out.begin(), out.end(), [](const Crossing &u, const Crossing &v) {
        return u.y < v.y || (u.y == v.y && u.slope < v.slope);
      });
    }

    struct Piece
    {
      double lo, hi;
      int    material;
    };

    State geostatic(Point p) const
    {
      // Beyond the mesh's x-range: the column at its nearest end.
      double                             x = std::clamp(p.x, x_lo, std::nextafter(x_hi, x_lo));
      thread_local std::vector<Crossing> cross;
      thread_local std::vector<Piece>    pieces, filled;
      crossings(x, cross);
      if (cross.empty())
        {
          // Between two parts of the mesh side by side (a curved element's point can
          // bulge out of its chords): the column of the nearest edge end.
          double best = std::numeric_limits<double>::infinity();
          for (const Edge &g : edges)
            for (const double e : {g.a.x, std::nextafter(g.b.x, g.a.x)})
              if (std::abs(e - x) < std::abs(best - x))
                best = e;
          x = best;
          crossings(x, cross);
        }
      pieces.clear();
      for (std::size_t k = 0; k + 1 < cross.size(); ++k)
        if (cross[k + 1].y > cross[k].y)
          pieces.push_back({cross[k].y, cross[k + 1].y, cross[k].above});
      // Gaps below the top of the mesh count as ground: each half of a gap is of the
      // material next to it (only material above a gap at the bottom).
      filled.clear();
      for (std::size_t k = 0; k < pieces.size(); ++k)
        {
          Piece q = pieces[k];
          if (q.material != void_region)
            {
              filled.push_back(q);
              continue;
            }
          std::size_t up = k + 1;
          while (up < pieces.size() && pieces[up].material == void_region)
            ++up;
          if (up == pieces.size())
            break; // above the top of the mesh
          const double hi = pieces[up - 1].hi;
          if (filled.empty())
            filled.push_back({q.lo, hi, pieces[up].material});
          else
            {
              const double mid = 0.5 * (q.lo + hi);
              filled.back().hi = mid;
              filled.push_back({mid, hi, pieces[up].material});
            }
          k = up - 1;
        }
      State s;
      if (filled.empty())
        return s;
      const double top = filled.back().hi;
      const double z_g = spec.ground ? spec.ground->at(x) : top;
      if (z_g > top)
        filled.push_back({top, z_g, filled.back().material});
      if (p.y < filled.front().lo)
        filled.front().lo = p.y;
      if (!(p.y < z_g))
        return s; // above the ground
      const double z_w =
          spec.water_table ? spec.water_table->at(x) : -std::numeric_limits<double>::infinity();
      double sv = 0.0;
      int    at = filled.front().material;
      for (const Piece &q : filled)
        {
          if (q.lo <= p.y && p.y < q.hi)
            at = q.material;
          const double lo = std::max(q.lo, p.y), hi = std::min(q.hi, z_g);
          if (!(hi > lo))
            continue;
          const Weights &w = materials[std::size_t(q.material)];
          // The part below the water table weighs γ_sat, the part above γ.
          const double wet = std::clamp(z_w, lo, hi) - lo;
          sv -= w.gamma_sat * wet + w.gamma * (hi - lo - wet);
        }
      const double u    = spec.water_table ? spec.water_unit_weight * std::max(0.0, z_w - p.y) : 0.0;
      const double sv_e = sv + u;
      const double sh   = materials[std::size_t(at)].k0 * sv_e - u;
      s.stress          = {sh, sv, 0.0};
      s.pore_pressure   = u;
      return s;
    }

    State points_at(Point p) const
    {
      std::vector<std::uint32_t> idx(nearest->n_nearest());
      std::vector<double>        w(nearest->n_nearest());
      const auto                 f = nearest->nearest(p, idx.data(), w.data());
      State                      s;
      if (f.at_point)
        {
          const auto &q = spec.points[idx[0]];
          s.stress      = {q[2], q[3], q[4]};
          return s;
        }
      double wsum = 0.0;
      for (unsigned j = 0; j < f.count; ++j)
        {
          const auto &q = spec.points[idx[j]];
          wsum += w[j];
          for (int k = 0; k < 3; ++k)
            s.stress[std::size_t(k)] += w[j] * q[std::size_t(2 + k)];
        }
      for (double &v : s.stress)
        v /= wsum;
      return s;
    }

    void build_geostatic(const Mesh &mesh, const std::vector<MaterialSpec> &specs)
    {
      std::map<int, int> material_of; // region → index into `materials`
      for (const MaterialSpec &m : specs)
        if (m.unit_weight && m.k0 && !material_of.count(m.region))
          {
            material_of[m.region] = int(materials.size());
            materials.push_back({*m.unit_weight, m.unit_weight_saturated.value_or(*m.unit_weight), *m.k0});
          }
      auto material = [&](int region, Point where) {
        const auto it = material_of.find(region);
        if (it == material_of.end())
          {
            Location loc;
            loc.where = where;
            throw InputError("initial_stress.geostatic: region " + std::to_string(region) +
                                 " has no material with \"unit_weight\" and \"K0\" (its element at " +
                                 format_point(where) +
                                 "); geostatic stress from the materials needs them for every region",
                             loc);
          }
        return it->second;
      };
      // Per undirected edge: the material on the left of min → max id and on its right.
      struct Sides
      {
        int left = void_region, right = void_region;
      };
      std::unordered_map<std::uint64_t, Sides> sides;
      sides.reserve(mesh.triangles.size() + mesh.quads.size());
      auto add_cell = [&](const VertexId *v, int n, int region) {
        Point c{0, 0};
        for (int k = 0; k < n; ++k)
          c = c + (1.0 / n) * mesh.points[v[k]];
        const int m = material(region, c);
        // Cells are counter-clockwise: each is on the left of its edges v_k → v_k+1.
        for (int k = 0; k < n; ++k)
          {
            const VertexId a = v[k], b = v[(k + 1) % n];
            Sides         &s           = sides[edge_key(a, b)];
            (a < b ? s.left : s.right) = m;
          }
      };
      for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
        add_cell(&mesh.triangles[3 * t], 3, mesh.triangle_region.empty() ? 0 : mesh.triangle_region[t]);
      for (std::size_t q = 0; q < mesh.n_quads(); ++q)
        add_cell(&mesh.quads[4 * q], 4, mesh.quad_region.empty() ? 0 : mesh.quad_region[q]);
      if (sides.empty())
        throw InputError("initial_stress.geostatic: the mesh has no elements to weigh");
      x_lo = std::numeric_limits<double>::infinity();
      x_hi = -x_lo;
      for (const auto &[key, s] : sides)
        {
          if (s.left == s.right)
            continue;
          VertexId a = VertexId(key >> 32), b = VertexId(key & 0xffffffffu);
          if (a > b)
            std::swap(a, b);
          Point pa = mesh.points[a], pb = mesh.points[b];
          x_lo = std::min({x_lo, pa.x, pb.x});
          x_hi = std::max({x_hi, pa.x, pb.x});
          if (pa.x == pb.x)
            continue; // vertical: the line just right of x never runs along it
          // Left end first; the side above a rightward edge is its left side.
          if (pa.x < pb.x)
            edges.push_back({pa, pb, s.right, s.left});
          else
            edges.push_back({pb, pa, s.left, s.right});
        }
      const std::size_t n_buckets = std::max<std::size_t>(1, std::size_t(std::sqrt(double(edges.size()))));
      buckets.assign(n_buckets, {});
      inv_width = x_hi > x_lo ? double(n_buckets) / (x_hi - x_lo) : 0.0;
      for (Index e = 0; e < edges.size(); ++e)
        {
          auto bucket = [&](double x) {
            return std::size_t(std::clamp((x - x_lo) * inv_width, 0.0, double(n_buckets - 1)));
          };
          for (std::size_t k = bucket(edges[e].a.x); k <= bucket(edges[e].b.x); ++k)
            buckets[k].push_back(e);
        }
    }
  };

  InitialStressField::InitialStressField(const InitialStressSpec &spec, const Mesh &mesh,
                                         const std::vector<MaterialSpec> &materials)
      : impl_(std::make_unique<Impl>())
  {
    Impl &m = *impl_;
    m.spec  = spec;
    if (spec.kind == InitialStressSpec::Kind::points && !spec.points.empty())
      {
        std::vector<Point> at;
        at.reserve(spec.points.size());
        for (const auto &q : spec.points)
          at.push_back({q[0], q[1]});
        m.nearest = std::make_unique<NearestPointWeights>(std::move(at), std::max(1u, spec.n_nearest));
      }
    else if (spec.kind == InitialStressSpec::Kind::geostatic && spec.from_materials)
      {
        // The materials' values (the domain's part is the reader's and
        // interpolate_analysis's, which have it).
        if (const auto problem = check_initial_stress(spec, materials, Domain{}))
          {
            Location loc;
            loc.where = problem->where;
            throw InputError(problem->path + ": " + problem->message, loc);
          }
        m.build_geostatic(mesh, materials);
      }
  }

  InitialStressField::~InitialStressField()                              = default;
  InitialStressField::InitialStressField(InitialStressField &&) noexcept = default;

  bool InitialStressField::has_water() const
  {
    return impl_->spec.kind == InitialStressSpec::Kind::geostatic && impl_->spec.from_materials &&
           impl_->spec.water_table.has_value();
  }

  InitialStressField::State InitialStressField::at(Point p) const
  {
    const InitialStressSpec &s = impl_->spec;
    if (s.kind == InitialStressSpec::Kind::points && impl_->nearest)
      return impl_->points_at(p);
    if (s.kind == InitialStressSpec::Kind::geostatic && s.from_materials)
      return impl_->geostatic(p);
    State st;
    st.stress = s.at(p);
    return st;
  }

  namespace
  {
    /// The top of the domain's segments just left (side < 0) or right (side > 0) of x,
    /// or −∞ where none is.
    double domain_top(const Domain &refined, double x, int side)
    {
      double top = -std::numeric_limits<double>::infinity();
      for (const Segment &g : refined.segments)
        {
          Point a = refined.points[g.a], b = refined.points[g.b];
          if (a.x > b.x)
            std::swap(a, b);
          if (!(a.x < b.x))
            continue;
          const bool crossed = side > 0 ? (a.x <= x && x < b.x) : (a.x < x && x <= b.x);
          if (!crossed)
            continue;
          const double y = x == a.x ? a.y : x == b.x ? b.y : a.y + (x - a.x) * ((b.y - a.y) / (b.x - a.x));
          top            = std::max(top, y);
        }
      return top;
    }
  } // namespace

  std::optional<InitialStressProblem> check_initial_stress(const InitialStressSpec         &spec,
                                                           const std::vector<MaterialSpec> &materials,
                                                           const Domain                    &domain)
  {
    if (spec.kind != InitialStressSpec::Kind::geostatic || !spec.from_materials)
      return std::nullopt;
    const std::string gp = "initial_stress.geostatic";
    for (std::size_t i = 0; i < materials.size(); ++i)
      {
        const MaterialSpec &m    = materials[i];
        const std::string   path = "materials[" + std::to_string(i) + "]";
        const std::string   what = "material " + std::to_string(i) +
                                 (m.name.empty() ? "" : " (\"" + m.name + "\")") + " of region " +
                                 std::to_string(m.region);
        if (!m.unit_weight || !m.k0)
          return InitialStressProblem{path,
                                      what + " has no \"" +
                                          std::string(m.unit_weight ? "K0" : "unit_weight") +
                                          "\", which geostatic stress from the materials needs",
                                      {}};
        if (!(*m.unit_weight >= 0.0))
          return InitialStressProblem{path + ".unit_weight",
                                      what + " has unit weight " + number(*m.unit_weight) +
                                          "; a unit weight must be zero or positive",
                                      {}};
        if (m.unit_weight_saturated && !(*m.unit_weight_saturated >= *m.unit_weight))
          return InitialStressProblem{path + ".unit_weight_saturated",
                                      what + " has saturated unit weight " +
                                          number(*m.unit_weight_saturated) + " below its unit weight " +
                                          number(*m.unit_weight) + " (water in the pores adds weight)",
                                      {}};
        if (!(*m.k0 > 0.0))
          return InitialStressProblem{
              path + ".K0", what + " has K0 = " + number(*m.k0) + "; K0 must be positive", {}};
      }
    auto has_material = [&](int region) {
      return std::any_of(materials.begin(), materials.end(),
                         [&](const MaterialSpec &m) { return m.region == region; });
    };
    for (std::size_t l = 0; l < domain.loops.size(); ++l)
      if (domain.loops[l].kind == LoopKind::region && !has_material(domain.loops[l].region_id))
        return InitialStressProblem{
            gp,
            "loop " + std::to_string(l) + " is of region " + std::to_string(domain.loops[l].region_id) +
                ", which no material names; geostatic stress from the materials needs the unit weight of "
                "every region",
            domain.loops[l].vertices.empty() ? std::optional<Point>{}
                                             : domain.points[domain.loops[l].vertices[0]]};
    for (const RegionSeed &r : domain.region_seeds)
      if (!has_material(r.region_id))
        return InitialStressProblem{gp,
                                    "the region seed of region " + std::to_string(r.region_id) +
                                        " names no material; geostatic stress from the materials needs the "
                                        "unit weight of every region",
                                    r.point};
    if (spec.water_table && !(spec.water_unit_weight > 0.0))
      return InitialStressProblem{
          gp + ".water_table.unit_weight", "the unit weight of the water must be positive", {}};
    if (domain.points.empty())
      return std::nullopt;
    const BoundingBox box = domain.bounding_box();
    for (const auto &[profile, name] :
         {std::pair{&spec.ground, "ground"}, std::pair{&spec.water_table, "water_table"}})
      if (*profile && (*profile)->points.size() > 1 &&
          ((*profile)->points.front().x > box.lo.x || (*profile)->points.back().x < box.hi.x))
        return InitialStressProblem{
            gp + "." + name,
            std::string("the ") + (name[0] == 'g' ? "ground" : "water table") +
                " runs from x = " + number((*profile)->points.front().x) + " to " +
                number((*profile)->points.back().x) + ", but the domain from x = " + number(box.lo.x) +
                " to " + number(box.hi.x) + "; extend it over the whole domain",
            (*profile)->points.front().x > box.lo.x ? (*profile)->points.front() : (*profile)->points.back()};
    if (!spec.water_table)
      return std::nullopt;
    // Between these abscissae the ground and the water table are linear, so checking
    // both sides of each is checking everywhere.
    const Domain        refined = domain.curves.empty() ? domain : domain.refined();
    std::vector<double> xs;
    for (const Point &q : refined.points)
      xs.push_back(q.x);
    for (const auto *profile : {&spec.ground, &spec.water_table})
      if (*profile)
        for (const Point &q : (*profile)->points)
          xs.push_back(q.x);
    std::sort(xs.begin(), xs.end());
    xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
    const double tol = 1e-9 * std::max(box.diagonal(), 1e-300);
    for (const double x : xs)
      for (const int side : {-1, 1})
        {
          if (x < box.lo.x || x > box.hi.x || (side < 0 && x == box.lo.x) || (side > 0 && x == box.hi.x))
            continue;
          const double ground = spec.ground ? (side > 0 ? spec.ground->at(x) : spec.ground->left_of(x))
                                            : domain_top(refined, x, side);
          const double water  = side > 0 ? spec.water_table->at(x) : spec.water_table->left_of(x);
          if (ground > -std::numeric_limits<double>::infinity() && water > ground + tol)
            return InitialStressProblem{
                gp + ".water_table",
                "the water table at x = " + number(x) + " is at z = " + number(water) +
                    ", above the ground at z = " + number(ground) +
                    "; water above the ground is not a pore pressure: lower the water "
                    "table to the ground there (ponding water is a \"hydrostatic\" load)",
                Point{x, water}};
        }
    return std::nullopt;
  }
} // namespace afd
