// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file regions.cpp
/// Stage 2 of the pipeline, after the boundary nodes: the constrained triangulation of
/// the boundary nodes and its regions.
///
/// Specificities of this implementation: the regions are the connected components of
/// the triangulation across unconstrained edges (Triangulation::components), so loop
/// orientation, holes and sub-domains need no connector lines. A component takes its
/// region from the domain's fill rule (for FillRule::loops the innermost loop around a
/// point of it; with curved segments the loops are the polygons of their boundary
/// nodes, which the components follow exactly), then seeds override it as in
/// Triangle: hole seeds remove their component, region seeds label theirs.

#include <afd/core/errors.h>
#include <afd/pipeline/regions.h>

#include <cmath>
#include <string>

namespace afd
{
  namespace
  {
    /// The region of a point strictly inside one part of the plane cut by the
    /// segments, by FillRule::loops: the innermost loop containing it decides.
    int region_by_loops(const Domain &d, const std::vector<double> &loop_area, Point p,
                        const std::vector<std::vector<Point>> &polygons)
    {
      int    best      = -1;
      double best_area = 0.0;
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        if ((best < 0 || loop_area[l] < best_area) &&
            (polygons.empty() ? locate_in_loop(d, d.loops[l], p) : locate_in_loop(polygons[l], p)) ==
                LoopSide::inside)
          {
            best      = static_cast<int>(l);
            best_area = loop_area[l];
          }
      if (best < 0 || d.loops[best].kind == LoopKind::hole)
        return Triangulation::no_label;
      return d.loops[best].region_id;
    }

    /// Labels every component of the boundary triangulation with its region id (or
    /// no_label outside the domain and in holes). `d` is the canonical domain; the
    /// seeds' errors name them as `input` numbers them (input_region_seed maps).
    class RegionClassifier
    {
    public:
      RegionClassifier(const Domain &d, const BoundaryNodes &bn, Triangulation &cdt)
          : d_(d)
          , bn_(bn)
          , cdt_(cdt)
      {
        comp_ = cdt_.components(&depth_);
        region_.assign(depth_.size(), Triangulation::no_label);
        seeded_.assign(depth_.size(), -1);
      }

      /// Each component enclosed by segments gets the region its fill rule gives.
      void label_by_fill_rule();
      /// Hole seeds remove their component.
      void apply_hole_seeds();
      /// Region seeds label their component.
      /// @throws InputError for a seed outside the domain, or in the same part as a
      /// hole seed or as a region seed with another id.
      void apply_region_seeds(const Domain &input, const std::vector<Index> &input_region_seed);
      /// Writes the component labels to the triangles.
      void write_labels();

    private:
      /// The component of the triangle containing p, or invalid_index outside.
      Index seed_component(Point p) const
      {
        const TriangleId t = cdt_.locate(p);
        if (t == invalid_index || !cdt_.is_live(t) || cdt_.touches_super(t))
          return invalid_index;
        return comp_[t];
      }

      const Domain        &d_;
      const BoundaryNodes &bn_;
      Triangulation       &cdt_;
      std::vector<Index>   comp_;
      std::vector<int>     depth_;
      std::vector<int>     region_;
      /// Which seed set each component: -1 none, -2 a hole seed, i ≥ 0 region seed i.
      std::vector<long> seeded_;
    };

    void RegionClassifier::label_by_fill_rule()
    {
      const Domain                   &d = d_;
      std::vector<std::vector<Point>> polygons;
      if (!d.curves.empty())
        for (std::size_t l = 0; l < d.loops.size(); ++l)
          polygons.push_back(loop_node_polygon(d, bn_, l));
      const std::size_t       n_comp = depth_.size();
      std::vector<TriangleId> sample(n_comp, invalid_index);
      for (TriangleId t = 0; t < cdt_.n_triangles(); ++t)
        if (cdt_.is_live(t) && comp_[t] != invalid_index && sample[comp_[t]] == invalid_index)
          sample[comp_[t]] = t;
      std::vector<double> loop_area(d.loops.size());
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        loop_area[l] = std::abs(d.loop_signed_area(l));

      for (std::size_t c = 0; c < n_comp; ++c)
        {
          if (depth_[c] == 0 || sample[c] == invalid_index)
            continue; // connected to the exterior without crossing a segment
          switch (d.fill_rule)
            {
            case FillRule::loops:
              {
                const TriangleId t = sample[c];
                const Point p = (1.0 / 3.0) * (cdt_.point(cdt_.vertex(t, 0)) + cdt_.point(cdt_.vertex(t, 1)) +
                                               cdt_.point(cdt_.vertex(t, 2)));
                region_[c]    = region_by_loops(d, loop_area, p, polygons);
                break;
              }
            case FillRule::even_odd:
              region_[c] = depth_[c] % 2 == 1 ? 0 : Triangulation::no_label;
              break;
            case FillRule::exterior:
              region_[c] = 0;
              break;
            }
        }
    }

    void RegionClassifier::apply_hole_seeds()
    {
      for (const Point &p : d_.hole_seeds)
        if (const Index c = seed_component(p); c != invalid_index && depth_[c] > 0)
          {
            region_[c] = Triangulation::no_label;
            seeded_[c] = -2;
          }
    }

    void RegionClassifier::apply_region_seeds(const Domain             &input,
                                              const std::vector<Index> &input_region_seed)
    {
      const Domain &d = d_;
      for (std::size_t i = 0; i < d.region_seeds.size(); ++i)
        {
          const RegionSeed &s  = d.region_seeds[i];
          const Index       in = input_region_seed.empty() ? Index(i) : input_region_seed[i];
          const Point       at = in < input.region_seeds.size() ? input.region_seeds[in].point : s.point;
          const Index       c  = seed_component(s.point);
          Location          where;
          where.file             = input.source;
          where.where            = at;
          const std::string name = "region seed " + std::to_string(in) + " at " + format_point(at);
          if (c == invalid_index || depth_[c] == 0)
            throw InputError(
                name + " (region " + std::to_string(s.region_id) +
                    ") lies outside the domain, so that region would be missing; put the seed inside "
                    "the part of the domain it names",
                where);
          if (seeded_[c] == -2)
            throw InputError(name + " (region " + std::to_string(s.region_id) +
                                 ") lies in the same part of the domain as a hole seed; remove one of them",
                             where);
          if (seeded_[c] >= 0 && d.region_seeds[seeded_[c]].region_id != s.region_id)
            {
              const Index other =
                  input_region_seed.empty() ? Index(seeded_[c]) : input_region_seed[seeded_[c]];
              throw InputError(name + " (region " + std::to_string(s.region_id) + ") and region seed " +
                                   std::to_string(other) + " (region " +
                                   std::to_string(d.region_seeds[seeded_[c]].region_id) +
                                   ") mark the same part of the domain with different region ids; keep one",
                               where);
            }
          region_[c] = s.region_id;
          seeded_[c] = static_cast<long>(i);
        }
    }

    void RegionClassifier::write_labels()
    {
      for (TriangleId t = 0; t < cdt_.n_triangles(); ++t)
        if (cdt_.is_live(t) && comp_[t] != invalid_index)
          cdt_.set_label(t, region_[comp_[t]]);
    }

    /// Calls f(a, b, c) with the corners of every labelled triangle, in triangle order.
    template <typename F> void for_each_labelled_triangle(const Triangulation &cdt, F &&f)
    {
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        if (cdt.is_live(t) && cdt.label(t) != Triangulation::no_label)
          f(cdt.point(cdt.vertex(t, 0)), cdt.point(cdt.vertex(t, 1)), cdt.point(cdt.vertex(t, 2)));
    }
  } // namespace

  Triangulation triangulate_boundary(const BoundaryNodes &bn, const CanonicalDomain &domain,
                                     std::vector<VertexId> &ids)
  {
    BoundingBox box;
    for (const Point &p : bn.points)
      box.add(p);
    Triangulation cdt(box, bn.points.size());
    ids = cdt.insert_points(bn.points);
    for (const BoundaryNodes::Piece &piece : bn.pieces)
      cdt.insert_constraint(ids[piece.a], ids[piece.b], piece.segment);
    RegionClassifier regions(domain.canonical(), bn, cdt);
    regions.label_by_fill_rule();
    regions.apply_hole_seeds();
    regions.apply_region_seeds(domain.input(), domain.input_region_seed());
    regions.write_labels();
    return cdt;
  }

  double labelled_area(const Triangulation &cdt)
  {
    double area = 0.0;
    for_each_labelled_triangle(cdt, [&](Point a, Point b, Point c) { area += 0.5 * cross(b - a, c - a); });
    return area;
  }

  double expected_triangles(const Triangulation &cdt, const SizeField &size)
  {
    double n = 0.0;
    for_each_labelled_triangle(
        cdt, [&](Point a, Point b, Point c) { n = add_expected_triangles(n, a, b, c, size); });
    return n;
  }
} // namespace afd
