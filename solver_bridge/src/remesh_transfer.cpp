/// @file remesh_transfer.cpp
/// Remeshing from deal.II cell errors and the transfer of deal.II vectors between
/// unrelated meshes (see remesh_transfer.h).

#include <afd/core/errors.h>
#include <afd/error_estimators/cell_mesh.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/field_transfer.h>
#include <afd/solver_bridge/remesh_transfer.h>

#include <deal.II/base/utilities.h>
#include <deal.II/dofs/dof_accessor.h>
#include <deal.II/fe/fe.h>
#include <deal.II/hp/fe_collection.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace afd
{
  // ---------------------------------------------------------------- parameters

  namespace
  {
    /// A real-valued entry of subsection "Remeshing" and the field it sets.
    struct DoubleEntry
    {
      const char *name;
      double     *field;
      double      lower; ///< smallest value the pattern accepts
      const char *documentation;
    };

    /// The real-valued entries, one table for declaring and parsing them.
    std::vector<DoubleEntry> double_entries(RemeshParameters &p)
    {
      return {
          {"Target error", &p.target_error, 0, "Estimate the next mesh should reach (0 = none)"},
          {"Target number of cells", &p.target_n_cells, 0,
           "Cells of the next mesh when no target error is set (0 = growth x current)"},
          {"Growth", &p.growth, 1, "At most this many times the current cells per step"},
          {"Initial size", &p.initial_h, 0, "Edge length of the first mesh"},
          {"Minimum size", &p.sizing.h_min, 0, "Lower clamp of the new sizes (0 = none)"},
          {"Maximum size", &p.sizing.h_max, 0, "Upper clamp of the new sizes (0 = none)"},
          {"Maximum refinement", &p.sizing.max_refine, 1, "A size shrinks at most by this factor per step"},
          {"Maximum coarsening", &p.sizing.max_coarsen, 1, "A size grows at most by this factor per step"},
          {"Gradation", &p.density.gradation, 0, "Limit of |grad h| of the size field (0 = none)"},
      };
    }
  } // namespace

  void RemeshParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using dealii::Utilities::to_string;
    RemeshParameters defaults;
    prm.enter_subsection("Remeshing");
    prm.declare_entry("Element kind", element_kind_name(defaults.element_kind),
                      dealii::Patterns::Selection("tri|triangles|mixed|quad|quads"),
                      "Cells of the new meshes: tri, mixed or quad (all quadrilaterals)");
    prm.declare_entry("Polynomial degree", to_string(defaults.degree), dealii::Patterns::Integer(1),
                      "Degree p of the solver's element (error density like h^(2p))");
    prm.declare_entry("Size rule", "equidistribution",
                      dealii::Patterns::Selection("equidistribution|zienkiewicz_zhu_1987"),
                      "How the error is spread over the new cells (size_from_error.h)");
    prm.declare_entry("Nearest density points", to_string(defaults.density.n_nearest),
                      dealii::Patterns::Integer(1),
                      "Density points interpolated at each place (eqs. (1)-(2))");
    for (const DoubleEntry &e : double_entries(defaults))
      prm.declare_entry(e.name, to_string(*e.field), dealii::Patterns::Double(e.lower), e.documentation);
    prm.leave_subsection();
  }

  void RemeshParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Remeshing");
    const std::string kind = prm.get("Element kind");
    if (!parse_element_kind(kind, element_kind))
      throw OptionError("Remeshing: unknown element kind '" + kind + "'");
    degree            = unsigned(prm.get_integer("Polynomial degree"));
    sizing.rule       = prm.get("Size rule") == "equidistribution" ? SizeRule::equidistribution
                                                                   : SizeRule::zienkiewicz_zhu_1987;
    density.n_nearest = unsigned(prm.get_integer("Nearest density points"));
    for (const DoubleEntry &e : double_entries(*this))
      *e.field = prm.get_double(e.name);
    prm.leave_subsection();
  }

  namespace
  {
    /// The parameters a RemeshTransfer cannot work with, as OptionError.
    const RemeshParameters &checked(const RemeshParameters &p)
    {
      if (!(p.initial_h > 0.0) || !std::isfinite(p.initial_h))
        throw OptionError("RemeshTransfer: initial_h must be positive, got " + std::to_string(p.initial_h));
      if (!(p.growth > 1.0))
        throw OptionError("RemeshTransfer: growth must exceed 1, got " + std::to_string(p.growth));
      if (p.degree == 0)
        throw OptionError("RemeshTransfer: the polynomial degree must be at least 1");
      return p;
    }

    /// `base` with every region meshed with the element kind of `p`.
    MeshOptions with_kind(MeshOptions base, const RemeshParameters &p)
    {
      base.quads.kind = p.element_kind;
      base.quads.region_kind.clear();
      return base;
    }

    /// The cells of one afd::Mesh cell (triangle, then quad numbering) sorted, to
    /// compare with a deal.II cell whose vertex order differs.
    std::vector<unsigned> sorted_cell_vertices(const Mesh &mesh, std::size_t c)
    {
      const std::size_t     nt = mesh.n_triangles();
      std::vector<unsigned> v;
      if (c < nt)
        v.assign(mesh.triangles.begin() + 3 * c, mesh.triangles.begin() + 3 * c + 3);
      else
        v.assign(mesh.quads.begin() + 4 * (c - nt), mesh.quads.begin() + 4 * (c - nt) + 4);
      std::sort(v.begin(), v.end());
      return v;
    }

    /// Whether `tria` is `mesh` as to_dealii made it: same vertices (bitwise) and the
    /// same cells in the same order (what the cell errors and the locator rely on).
    bool same_mesh(const Mesh &mesh, const dealii::Triangulation<2> &tria)
    {
      if (tria.n_vertices() != mesh.n_vertices() ||
          tria.n_active_cells() != mesh.n_triangles() + mesh.n_quads() || tria.n_levels() != 1)
        return false;
      const auto &vertices = tria.get_vertices();
      for (std::size_t v = 0; v < vertices.size(); ++v)
        if (vertices[v][0] != mesh.points[v].x || vertices[v][1] != mesh.points[v].y)
          return false;
      for (const auto &cell : tria.active_cell_iterators())
        {
          std::vector<unsigned> v;
          for (const unsigned k : cell->vertex_indices())
            v.push_back(cell->vertex_index(k));
          std::sort(v.begin(), v.end());
          if (v != sorted_cell_vertices(mesh, cell->active_cell_index()))
            return false;
        }
      return true;
    }

    /// A cell error of the wrong length is the caller's bug (ContractError); a
    /// negative or non-finite value is bad data (InputError, with the cell's place).
    void check_cell_error(const std::vector<double> &error, const Mesh &mesh)
    {
      const std::size_t n_cells = mesh.n_triangles() + mesh.n_quads();
      if (error.size() != n_cells)
        throw ContractError("RemeshTransfer::remesh: " + std::to_string(error.size()) + " cell errors for " +
                            std::to_string(n_cells) + " active cells");
      for (std::size_t c = 0; c < error.size(); ++c)
        if (!(error[c] >= 0.0) || !std::isfinite(error[c]))
          {
            const auto v = sorted_cell_vertices(mesh, c);
            Location   loc;
            loc.where = mesh.points[v[0]];
            throw InputError("RemeshTransfer::remesh: the error of cell " + std::to_string(c) + " is " +
                                 std::to_string(error[c]) + " (must be finite and >= 0)",
                             loc);
          }
    }

    /// Cells per model cell of `mesh` if its size field was a uniform h (the
    /// equilateral-triangle count model of size_from_error).
    double cells_per_model_cell(const Mesh &mesh, double h)
    {
      double total = 0.0;
      for (const double a : cell_areas(make_mixed_cell_mesh(mesh)))
        total += a;
      return double(mesh.n_triangles() + mesh.n_quads()) / (total / (equilateral_area_per_edge2 * h * h));
    }
  } // namespace

  // ---------------------------------------------------------------- meshing

  RemeshTransfer::RemeshTransfer(const Domain &domain, const RemeshParameters &parameters)
      : parameters_(checked(parameters))
      , mesher_(domain, with_kind(MeshOptions{}, parameters))
  {
    parameters_.density.bounds = mesher_.domain().bounding_box();
  }

  RemeshTransfer::RemeshTransfer(const InputModel &model, const RemeshParameters &parameters)
      : parameters_(checked(parameters))
      , mesher_(model.domain, with_kind(model.mesh_options, parameters))
  {
    parameters_.density.bounds = mesher_.domain().bounding_box();
  }

  RemeshTransfer::RemeshTransfer(const std::string &input_path, const RemeshParameters &parameters)
      : RemeshTransfer(read_input(input_path), parameters)
  {
  }

  RemeshTransfer::~RemeshTransfer() = default;

  [[noreturn]] void RemeshTransfer::refuse_vector_type()
  {
    throw ContractError("RemeshTransfer::interpolate: only dealii::Vector<double> on a serial triangulation "
                        "is supported so far (distributed vectors are not done yet)");
  }

  const Mesh &RemeshTransfer::mesh() const
  {
    if (!mesh_)
      throw ContractError("RemeshTransfer::mesh: no mesh yet (call make_initial_mesh first)");
    return *mesh_;
  }

  const Mesh &RemeshTransfer::old_mesh() const
  {
    if (!old_mesh_)
      throw ContractError("RemeshTransfer::old_mesh: no remesh yet");
    return *old_mesh_;
  }

  Mesh RemeshTransfer::generate_into(const SizeField &size, dealii::Triangulation<2> &tria) const
  {
    Mesh mesh = mesher_.generate(size).mesh;
    // Built aside and copied, so that a failure leaves `tria` as it was.
    dealii::Triangulation<2> built;
    DealiiMeshOptions        options;
    options.curve_manifolds = true;
    to_dealii(mesh, built, options);
    tria.clear();
    tria.copy_triangulation(built);
    attach_curve_manifolds(mesher_.domain(), tria, options.first_curve_manifold);
    return mesh;
  }

  void RemeshTransfer::make_initial_mesh(dealii::Triangulation<2> &tria)
  {
    Mesh mesh             = generate_into(UniformSizeField(parameters_.initial_h), tria);
    cells_per_model_cell_ = cells_per_model_cell(mesh, parameters_.initial_h);
    mesh_                 = std::make_unique<Mesh>(std::move(mesh));
    old_mesh_.reset();
    old_evaluator_.reset();
  }

  void RemeshTransfer::remesh(const dealii::Triangulation<2> &old_tria,
                              const dealii::Vector<float> &cell_error, dealii::Triangulation<2> &new_tria)
  {
    remesh(old_tria, std::vector<double>(cell_error.begin(), cell_error.end()), new_tria);
  }

  void RemeshTransfer::remesh(const dealii::Triangulation<2> &old_tria,
                              const dealii::Vector<double> &cell_error, dealii::Triangulation<2> &new_tria)
  {
    remesh(old_tria, std::vector<double>(cell_error.begin(), cell_error.end()), new_tria);
  }

  SizeFromErrorResult RemeshTransfer::sizes_for(const Mesh &old, const std::vector<double> &error) const
  {
    const CellMesh            cells = make_mixed_cell_mesh(old);
    const std::vector<double> area  = cell_areas(cells);
    std::vector<double>       size(area.size());
    for (std::size_t c = 0; c < area.size(); ++c) // the edge of the equilateral triangle of this area
      size[c] = std::sqrt(area[c] / equilateral_area_per_edge2);
    const double         cap    = parameters_.growth * double(area.size());
    SizeFromErrorOptions sizing = parameters_.sizing;
    sizing.order                = parameters_.degree;
    SizeFromErrorResult result;
    if (parameters_.target_error > 0.0)
      {
        sizing.tolerance      = parameters_.target_error;
        sizing.target_n_cells = 0.0;
        result                = size_from_error(error, size, area, cell_centroids(cells), sizing);
        if (result.predicted_n_cells <= cap)
          return result;
      }
    // A budget: the target number of cells, or growth × the current, at most the cap.
    sizing.tolerance = 0.0;
    sizing.target_n_cells =
        parameters_.target_n_cells > 0.0 ? std::min(parameters_.target_n_cells, cap) : cap;
    return size_from_error(error, size, area, cell_centroids(cells), sizing);
  }

  void RemeshTransfer::remesh(const dealii::Triangulation<2> &old_tria, const std::vector<double> &cell_error,
                              dealii::Triangulation<2> &new_tria)
  {
    // The old mesh: the last one made, or (remeshing it again) the one before.
    const bool from_current = mesh_ && same_mesh(*mesh_, old_tria);
    if (!from_current && !(old_mesh_ && same_mesh(*old_mesh_, old_tria)))
      throw ContractError("RemeshTransfer::remesh: the old triangulation is not the last mesh this object "
                          "made (nor the one before it): different cells or vertices");
    if (&old_tria == &new_tria)
      throw ContractError("RemeshTransfer::remesh: the old and the new triangulation must differ");
    const Mesh &old = from_current ? *mesh_ : *old_mesh_;
    check_cell_error(cell_error, old);

    SizeFromErrorResult sizes = sizes_for(old, cell_error);
    // Scaled so that the mesher makes the number of cells the model predicts.
    for (DensityPoint &p : sizes.density_points)
      p.h *= std::sqrt(cells_per_model_cell_);
    Mesh next = generate_into(DensitySizeField(sizes.density_points, parameters_.density), new_tria);

    // Commit: nothing below throws for valid meshes.
    cells_per_model_cell_ *= double(next.n_triangles() + next.n_quads()) / sizes.predicted_n_cells;
    if (from_current)
      {
        old_mesh_      = std::move(mesh_);
        old_evaluator_ = std::make_unique<FieldEvaluator>(*old_mesh_);
      }
    mesh_  = std::make_unique<Mesh>(std::move(next));
    sizes_ = std::move(sizes);
  }

  // ---------------------------------------------------------------- transfer

  namespace
  {
    using DofCell = dealii::DoFHandler<2>::active_cell_iterator;

    /// Unit point `u` of `cell` in real space by the straight-sided map: affine on
    /// deal.II's simplex (vertices at (0,0), (1,0), (0,1)), bilinear on the quad
    /// (vertices lexicographic: (0,0), (1,0), (0,1), (1,1)).
    Point map_to_real(const DofCell &cell, const dealii::Point<2> &u)
    {
      const dealii::Point<2> v0 = cell->vertex(0), v1 = cell->vertex(1), v2 = cell->vertex(2);
      dealii::Point<2>       x;
      if (cell->n_vertices() == 3)
        x = v0 + u[0] * (v1 - v0) + u[1] * (v2 - v0);
      else
        x = (1 - u[0]) * (1 - u[1]) * v0 + u[0] * (1 - u[1]) * v1 + (1 - u[0]) * u[1] * v2 +
            u[0] * u[1] * cell->vertex(3);
      return {x[0], x[1]};
    }

    /// The vertices of cell c of `mesh` in the order of Mesh::triangles / quads (the
    /// order of CellLocation::weights).
    const VertexId *cell_vertices(const Mesh &mesh, Index c)
    {
      const std::size_t nt = mesh.n_triangles();
      return c < nt ? &mesh.triangles[3 * c] : &mesh.quads[4 * (c - nt)];
    }

    /// The reference point on the deal.II cell `cell` of a located point. The
    /// locator's weights belong to afd's vertex order (counter-clockwise), deal.II's
    /// cell may list the same vertices in another order (lexicographic quads, rotated
    /// by consistently_order_cells), so each weight is matched by global vertex id:
    /// on the simplex the coordinates are the weights of vertices 1 and 2; on the
    /// quad ξ is the sum of the bilinear weights of the vertices with ξ = 1 (1 and 3),
    /// η of those with η = 1 (2 and 3).
    dealii::Point<2> reference_point(const CellLocation &loc, const VertexId *vertices, const DofCell &cell)
    {
      auto weight = [&](unsigned k) {
        const unsigned g = cell->vertex_index(k);
        for (unsigned j = 0; j < loc.n_vertices; ++j)
          if (vertices[j] == g)
            return loc.weights[j];
        return 0.0;
      };
      if (cell->n_vertices() == 3)
        return {weight(1), weight(2)};
      return {weight(1) + weight(3), weight(2) + weight(3)};
    }

    /// Adds, for each vector v, the old function at `ref` on `cell` to values[v][q]:
    /// the sum of the cell's dof values times the shape functions there.
    void add_old_values(const DofCell &cell, const dealii::Point<2> &ref,
                        const std::vector<const dealii::Vector<double> *> &vectors, unsigned q,
                        std::vector<std::vector<dealii::Vector<double>>> &values,
                        std::vector<dealii::types::global_dof_index>     &dofs)
    {
      const auto &fe = cell->get_fe();
      dofs.resize(fe.n_dofs_per_cell());
      cell->get_dof_indices(dofs);
      for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
        {
          // A primitive shape function is non-zero in one component only.
          const bool     primitive = fe.is_primitive(i);
          const unsigned c0        = primitive ? fe.system_to_component_index(i).first : 0;
          const unsigned c1        = primitive ? c0 + 1 : fe.n_components();
          for (unsigned c = c0; c < c1; ++c)
            {
              const double s = primitive ? fe.shape_value(i, ref) : fe.shape_value_component(i, ref, c);
              for (std::size_t v = 0; v < vectors.size(); ++v)
                values[v][q][c] += (*vectors[v])[dofs[i]] * s;
            }
        }
    }
  } // namespace

  void RemeshTransfer::check_transfer_arguments(
      const dealii::DoFHandler<2> &old_dof, const std::vector<const dealii::Vector<double> *> &old_vectors,
      const dealii::DoFHandler<2> &new_dof, const std::vector<dealii::Vector<double> *> &new_vectors) const
  {
    const std::string what = "RemeshTransfer::interpolate: ";
    if (!old_evaluator_)
      throw ContractError(what + "no remesh yet");
    // Before get_triangulation(): a handler without elements may have none.
    if (old_dof.get_fe_collection().size() == 0 || new_dof.get_fe_collection().size() == 0)
      throw ContractError(what + "call distribute_dofs on both DoFHandlers first");
    if (!same_mesh(*old_mesh_, old_dof.get_triangulation()))
      throw ContractError(what + "the old DoFHandler is not on the old triangulation of the last remesh");
    if (!same_mesh(*mesh_, new_dof.get_triangulation()))
      throw ContractError(what + "the new DoFHandler is not on the new triangulation of the last remesh");
    if (old_dof.get_fe_collection().n_components() != new_dof.get_fe_collection().n_components())
      throw ContractError(what + "the old and new elements have different numbers of components");
    for (unsigned i = 0; i < new_dof.get_fe_collection().size(); ++i)
      if (!new_dof.get_fe_collection()[i].has_generalized_support_points())
        throw ContractError(what + "the new element " + new_dof.get_fe_collection()[i].get_name() +
                            " has no generalised support points");
    if (old_vectors.size() != new_vectors.size())
      throw ContractError(what + std::to_string(old_vectors.size()) + " old vectors but " +
                          std::to_string(new_vectors.size()) + " new ones");
    for (std::size_t v = 0; v < old_vectors.size(); ++v)
      if (old_vectors[v]->size() != old_dof.n_dofs() || new_vectors[v]->size() != new_dof.n_dofs())
        throw ContractError(what + "vector " + std::to_string(v) + " has " +
                            std::to_string(old_vectors[v]->size()) + " old / " +
                            std::to_string(new_vectors[v]->size()) + " new entries for " +
                            std::to_string(old_dof.n_dofs()) + " / " + std::to_string(new_dof.n_dofs()) +
                            " degrees of freedom (size the new vector with new_dof.n_dofs())");
  }

  void RemeshTransfer::interpolate_vectors(const dealii::DoFHandler<2>                       &old_dof,
                                           const std::vector<const dealii::Vector<double> *> &old_vectors,
                                           const dealii::DoFHandler<2>                       &new_dof,
                                           const std::vector<dealii::Vector<double> *> &new_vectors) const
  {
    check_transfer_arguments(old_dof, old_vectors, new_dof, new_vectors);
    // Old cells by active index: the locator's cell number (triangles, then quads).
    std::vector<DofCell> old_cells(old_dof.get_triangulation().n_active_cells());
    for (const auto &cell : old_dof.active_cell_iterators())
      old_cells[cell->active_cell_index()] = cell;
    // Written aside and swapped in at the end (nothing below throws for valid input).
    std::vector<dealii::Vector<double>> result(new_vectors.size(), dealii::Vector<double>(new_dof.n_dofs()));
    const unsigned                      n_components = new_dof.get_fe_collection().n_components();
    std::vector<dealii::types::global_dof_index> old_dofs, new_dofs;
    for (const auto &cell : new_dof.active_cell_iterators())
      {
        const auto                                      &fe   = cell->get_fe();
        const auto                                      &unit = fe.get_generalized_support_points();
        std::vector<std::vector<dealii::Vector<double>>> values(
            new_vectors.size(),
            std::vector<dealii::Vector<double>>(unit.size(), dealii::Vector<double>(n_components)));
        // The support points of one cell are close: each search starts from the last.
        TriangleId hint = invalid_index;
        for (unsigned q = 0; q < unit.size(); ++q)
          {
            const CellLocation loc = old_evaluator_->locate(map_to_real(cell, unit[q]), hint);
            hint                   = loc.hint;
            const DofCell &old     = old_cells[loc.cell];
            add_old_values(old, reference_point(loc, cell_vertices(*old_mesh_, loc.cell), old), old_vectors,
                           q, values, old_dofs);
          }
        new_dofs.resize(fe.n_dofs_per_cell());
        cell->get_dof_indices(new_dofs);
        std::vector<double> local(fe.n_dofs_per_cell());
        for (std::size_t v = 0; v < new_vectors.size(); ++v)
          {
            fe.convert_generalized_support_point_values_to_dof_values(values[v], local);
            for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
              result[v][new_dofs[i]] = local[i];
          }
      }
    for (std::size_t v = 0; v < new_vectors.size(); ++v)
      new_vectors[v]->swap(result[v]);
  }
} // namespace afd
