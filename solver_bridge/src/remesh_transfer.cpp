// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file remesh_transfer.cpp
/// Remeshing from deal.II cell errors and the transfer of deal.II vectors between
/// unrelated meshes (see remesh_transfer.h).

#include <afd/core/errors.h>
#include <afd/core/topology.h>
#include <afd/error_estimators/cell_mesh.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/distributed.h>
#include <afd/solver_bridge/field_transfer.h>
#include <afd/solver_bridge/remesh_transfer.h>

#include "lagrange_evaluation.h"
#include "transfer_support.h"

#include <deal.II/base/function.h>
#include <deal.II/base/utilities.h>
#include <deal.II/dofs/dof_accessor.h>
#include <deal.II/fe/fe.h>
#include <deal.II/fe/fe_values_extractors.h>
#include <deal.II/hp/fe_collection.h>
#include <deal.II/hp/fe_values.h>
#include <deal.II/numerics/vector_tools.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>

namespace afd
{
  using namespace transfer_support;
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
          {"Target error", &p.sizing.tolerance, 0, "Estimate the next mesh should reach (0 = none)"},
          {"Target number of cells", &p.sizing.target_n_cells, 0,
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
    prm.declare_entry("Polynomial degree", to_string(defaults.sizing.order), dealii::Patterns::Integer(1),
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
    sizing.order      = unsigned(prm.get_integer("Polynomial degree"));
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
      if (p.sizing.order == 0)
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

    /// The vertices of one afd::Mesh cell (triangle, then quad numbering) sorted, to
    /// compare with a deal.II cell whose vertex order differs (unused entries 0).
    std::array<unsigned, 4> sorted_cell_vertices(const Mesh &mesh, std::size_t c)
    {
      const std::size_t       nt = mesh.n_triangles();
      std::array<unsigned, 4> v{};
      const unsigned          n = c < nt ? 3 : 4;
      const VertexId         *u = c < nt ? &mesh.triangles[3 * c] : &mesh.quads[4 * (c - nt)];
      std::copy(u, u + n, v.begin());
      std::sort(v.begin(), v.begin() + n);
      return v;
    }

    /// Whether `tria` is `mesh` as to_dealii made it: same vertices (bitwise) and the
    /// same cells in the same order (what the cell errors and the locator rely on).
    /// Without allocations: it runs on both meshes at every interpolate.
    bool same_serial_mesh(const Mesh &mesh, const dealii::Triangulation<2> &tria)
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
          std::array<unsigned, 4> v{};
          const unsigned          n = cell->n_vertices();
          for (unsigned k = 0; k < n; ++k)
            v[k] = cell->vertex_index(k);
          std::sort(v.begin(), v.begin() + n);
          const std::size_t c = cell->active_cell_index();
          if ((n == 3) != (c < mesh.n_triangles()) || v != sorted_cell_vertices(mesh, c))
            return false;
        }
      return true;
    }

    /// same_serial_mesh, or same_distributed_mesh (collective) on a fully distributed
    /// triangulation.
    bool same_mesh(const Mesh &mesh, const dealii::Triangulation<2> &tria)
    {
      if (const auto *d = dynamic_cast<const dealii::parallel::fullydistributed::Triangulation<2> *>(&tria))
        return same_distributed_mesh(mesh, *d);
      return same_serial_mesh(mesh, tria);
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
      , analysis_(model.analysis)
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
    throw ContractError(
        "RemeshTransfer::interpolate: takes dealii::Vector<double> on a serial triangulation, "
        "or LinearAlgebra::distributed::Vector<double>, TrilinosWrappers::MPI::Vector or "
        "PETScWrappers::MPI::Vector on a parallel::fullydistributed triangulation");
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
    Mesh              mesh = mesher_.generate(size).mesh;
    DealiiMeshOptions options;
    options.curve_manifolds = true;
    if (auto *distributed = dynamic_cast<dealii::parallel::fullydistributed::Triangulation<2> *>(&tria))
      {
        // Every rank made the same mesh; each builds its part of it.
        distributed->clear();
        to_distributed(mesh, *distributed, options);
        attach_curve_manifolds(mesher_.domain(), *distributed, options.first_curve_manifold);
        return mesh;
      }
    // Built aside and copied, so that a failure leaves `tria` as it was.
    dealii::Triangulation<2> built;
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
    SizeFromErrorResult  result;
    if (parameters_.sizing.tolerance > 0.0)
      {
        sizing.target_n_cells = 0.0;
        result                = size_from_error(error, size, area, cell_centroids(cells), sizing);
        if (result.predicted_n_cells <= cap)
          return result;
      }
    // A budget: the target number of cells, or growth × the current, at most the cap.
    sizing.tolerance = 0.0;
    sizing.target_n_cells =
        parameters_.sizing.target_n_cells > 0.0 ? std::min(parameters_.sizing.target_n_cells, cap) : cap;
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
    const auto *distributed =
        dynamic_cast<const dealii::parallel::fullydistributed::Triangulation<2> *>(&old_tria);
    if ((distributed != nullptr) !=
        (dynamic_cast<const dealii::parallel::fullydistributed::Triangulation<2> *>(&new_tria) != nullptr))
      throw ContractError("RemeshTransfer::remesh: the old and the new triangulation must both be "
                          "parallel::fullydistributed or both serial");
    // In parallel each rank has its own cells' errors: the whole field by coarse cell id.
    const std::vector<double> error =
        distributed ? gathered_cell_error(*distributed, cell_error, old.n_triangles() + old.n_quads())
                    : cell_error;
    check_cell_error(error, old);

    SizeFromErrorResult sizes = sizes_for(old, error);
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
    /// The active cells of `dof` by active index: the locator's cell number (triangles,
    /// then quads).
    std::vector<DofCell> cells_by_active_index(const dealii::DoFHandler<2> &dof)
    {
      std::vector<DofCell> cells(dof.get_triangulation().n_active_cells());
      for (const auto &cell : dof.active_cell_iterators())
        cells[cell->active_cell_index()] = cell;
      return cells;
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
    if (dynamic_cast<const dealii::parallel::TriangulationBase<2> *>(&old_dof.get_triangulation()) ||
        dynamic_cast<const dealii::parallel::TriangulationBase<2> *>(&new_dof.get_triangulation()))
      throw ContractError(what +
                          "dealii::Vector<double> on a parallel triangulation: use a distributed vector "
                          "(LinearAlgebra::distributed::Vector<double>, TrilinosWrappers::MPI::Vector, "
                          "PETScWrappers::MPI::Vector)");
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

  namespace
  {
    /// What the fast transfer reads of each old cell, by active cell index: its dof
    /// indices (flat), fe index and deal.II vertex indices.
    struct OldCellTable
    {
      std::vector<std::size_t>                     offset;
      std::vector<dealii::types::global_dof_index> dofs;
      std::vector<unsigned>                        fe_index;
      std::vector<std::array<unsigned, 4>>         vertices;
      std::vector<unsigned char>                   n_vertices;
      /// The cell's vertices in deal.II's order (the straight cell of the locator).
      std::vector<std::array<Point, 4>> x;
      /// The cell across each edge of the counter-clockwise ring of walk()
      /// (invalid_index at the boundary).
      std::vector<std::array<unsigned, 4>> across;

      explicit OldCellTable(const dealii::DoFHandler<2> &dof)
      {
        const std::size_t n = dof.get_triangulation().n_active_cells();
        offset.assign(n + 1, 0);
        fe_index.resize(n);
        vertices.resize(n);
        n_vertices.resize(n);
        x.resize(n);
        across.resize(n);
        for (const auto &cell : dof.active_cell_iterators())
          offset[cell->active_cell_index() + 1] = cell->get_fe().n_dofs_per_cell();
        for (std::size_t c = 0; c < n; ++c)
          offset[c + 1] += offset[c];
        dofs.resize(offset[n]);
        std::vector<dealii::types::global_dof_index> local;
        for (const auto &cell : dof.active_cell_iterators())
          {
            const std::size_t c = cell->active_cell_index();
            local.resize(cell->get_fe().n_dofs_per_cell());
            cell->get_dof_indices(local);
            std::copy(local.begin(), local.end(), dofs.begin() + std::ptrdiff_t(offset[c]));
            fe_index[c]   = cell->active_fe_index();
            n_vertices[c] = static_cast<unsigned char>(cell->n_vertices());
            for (unsigned k = 0; k < cell->n_vertices(); ++k)
              {
                vertices[c][k] = cell->vertex_index(k);
                x[c][k]        = {cell->vertex(k)[0], cell->vertex(k)[1]};
              }
            // The faces in the order of the counter-clockwise ring: a triangle's face
            // f joins vertices f and f + 1; a quad's ring v0 v1 v3 v2 crosses faces
            // 2 (η = 0), 1 (ξ = 1), 3 (η = 1), 0 (ξ = 0).
            static constexpr unsigned quad_face[4] = {2, 1, 3, 0};
            for (unsigned k = 0; k < cell->n_vertices(); ++k)
              {
                const unsigned f = cell->n_vertices() == 3 ? k : quad_face[k];
                across[c][k]     = cell->at_boundary(f) ? unsigned(invalid_index)
                                                        : unsigned(cell->neighbor(f)->active_cell_index());
              }
          }
      }

      /// The cell holding p found by a visibility walk over the old cells from cell
      /// `c` (the last point's cell: the points come in Morton order, so the walk is
      /// short), with p's reference point there; invalid_index when the walk reaches
      /// the boundary, runs long or ends where reference_in() cannot decide, so that
      /// the locator (which also takes points outside the mesh) answers instead.
      /// Cheaper than the locator's walk over the triangles it splits the quads into,
      /// followed by its Newton's method: one cell and its neighbours in a few cache
      /// lines, no shape gradients.
      std::size_t walk(std::size_t c, Point p, dealii::Point<2> &ref) const
      {
        constexpr double margin = 1e-12;
        std::size_t      from   = invalid_index;
        for (int step = 0; step < 32; ++step)
          {
            const auto    &v       = x[c];
            const unsigned n       = n_vertices[c];
            const Point    ring[4] = {v[0], v[1], n == 3 ? v[2] : v[3], n == 3 ? v[0] : v[2]};
               unsigned exit = 4;
            for (unsigned k = 0; k < n; ++k)
              {
                const Point e = (k + 1 < n ? ring[k + 1] : ring[0]) - ring[k];
                if (cross(e, p - ring[k]) < -margin * dot(e, e) && across[c][k] != from)
                  {
                    exit = k;
                    break;
                  }
              }
            if (exit == 4)
              return reference_in(c, p, ref) ? c : std::size_t(invalid_index);
            if (across[c][exit] == unsigned(invalid_index))
              return invalid_index;
            from = c;
            c    = across[c][exit];
          }
        return invalid_index;
      }

      /// Whether p lies in cell c (up to a rounding margin), and then its reference
      /// point there. A point of the new mesh often falls into the old cell of the
      /// point before it (Morton order), and this test with the cell's own vertices
      /// costs far less than a walk of the locator. The reference point is the exact
      /// inverse of the cell's affine (triangle) or bilinear (quadrilateral) map, by
      /// Newton's method on the quad started from the affine part (exact for a
      /// parallelogram); false also when Newton does not converge to round-off, so
      /// that the locator decides.
      bool reference_in(std::size_t c, Point p, dealii::Point<2> &ref) const
      {
        constexpr double margin = 1e-12;
        const auto      &v      = x[c];
        if (n_vertices[c] == 3)
          {
            const Point  e1 = v[1] - v[0], e2 = v[2] - v[0], d = p - v[0];
            const double det = cross(e1, e2);
            const double l1 = cross(d, e2) / det, l2 = cross(e1, d) / det;
            if (!(l1 >= -margin && l2 >= -margin && 1.0 - l1 - l2 >= -margin))
              return false;
            ref = {l1, l2};
            return true;
          }
        // deal.II's quad: v0 (0,0), v1 (1,0), v2 (0,1), v3 (1,1); its boundary
        // counter-clockwise is v0 v1 v3 v2.
        const Point a = v[1] - v[0], b = v[2] - v[0], q = v[3] - v[1] - v[2] + v[0];
        const Point ring[4] = {v[0], v[1], v[3], v[2]};
        for (int k = 0; k < 4; ++k)
          {
            const Point e = ring[(k + 1) % 4] - ring[k];
            if (cross(e, p - ring[k]) < -margin * dot(e, e))
              return false;
          }
        const Point  d   = p - v[0];
        const double det = cross(a, b);
        double       xi = cross(d, b) / det, eta = cross(a, d) / det;
        for (int it = 0; it < 8; ++it)
          {
            const Point  r  = d - (xi * a + eta * b + xi * eta * q);
            const Point  jx = a + eta * q, je = b + xi * q;
            const double dj  = cross(jx, je);
            const double dxi = cross(r, je) / dj, deta = cross(jx, r) / dj;
            xi += dxi;
            eta += deta;
            if (std::abs(dxi) + std::abs(deta) < 1e-14)
              {
                ref = {std::clamp(xi, 0.0, 1.0), std::clamp(eta, 0.0, 1.0)};
                return true;
              }
          }
        return false;
      }

      /// reference_point() on the cached vertex indices.
      dealii::Point<2> reference_point(const CellLocation &loc, const VertexId *afd_vertices,
                                       std::size_t c) const
      {
        auto weight = [&](unsigned k) {
          for (unsigned j = 0; j < loc.n_vertices; ++j)
            if (afd_vertices[j] == vertices[c][k])
              return loc.weights[j];
          return 0.0;
        };
        if (n_vertices[c] == 3)
          return {weight(1), weight(2)};
        return {weight(1) + weight(3), weight(2) + weight(3)};
      }
    };
  } // namespace

  void RemeshTransfer::interpolate_vectors(const dealii::DoFHandler<2>                       &old_dof,
                                           const std::vector<const dealii::Vector<double> *> &old_vectors,
                                           const dealii::DoFHandler<2>                       &new_dof,
                                           const std::vector<dealii::Vector<double> *> &new_vectors) const
  {
    check_transfer_arguments(old_dof, old_vectors, new_dof, new_vectors);
    // Written aside and swapped in at the end (nothing below throws for valid input).
    std::vector<dealii::Vector<double>> result(new_vectors.size(), dealii::Vector<double>(new_dof.n_dofs()));
    const std::unique_ptr<ComponentEvaluation> fast = ComponentEvaluation::make(old_dof.get_fe_collection());
    if (fast && nodal_elements(new_dof.get_fe_collection()))
      interpolate_nodal(*fast, old_dof, old_vectors, new_dof, result);
    else
      interpolate_generalised(old_dof, old_vectors, new_dof, result);
    for (std::size_t v = 0; v < new_vectors.size(); ++v)
      new_vectors[v]->swap(result[v]);
  }

  void RemeshTransfer::interpolate_nodal(const ComponentEvaluation                         &old_values,
                                         const dealii::DoFHandler<2>                       &old_dof,
                                         const std::vector<const dealii::Vector<double> *> &old_vectors,
                                         const dealii::DoFHandler<2>                       &new_dof,
                                         std::vector<dealii::Vector<double>>               &result) const
  {
    // 1. The distinct support points: each new dof once, each point once for all its
    //    components and vectors.
    const DistinctSupportPoints points(new_dof, new_dof.n_dofs(),
                                       [](dealii::types::global_dof_index g) { return std::size_t(g); });
    // 2. Located in Morton order: consecutive points are neighbours, so each walk
    //    starts from the last point's cell and stays in cache (the new mesh's cell
    //    order jumps between the fronts it was made by).
    const std::vector<std::size_t> order = morton_order(points.x);
    // 3. The old function at each point, through the monomial tables.
    const OldCellTable old(old_dof);
    TriangleId         hint = invalid_index;
    std::size_t        oc   = invalid_index;
    dealii::Point<2>   ref;
    for (const std::size_t k : order)
      {
        // A walk from the last point's cell first, the locator when it cannot tell.
        const std::size_t found = oc == invalid_index ? oc : old.walk(oc, points.x[k], ref);
        if (found != invalid_index)
          oc = found;
        else
          {
            const CellLocation loc = old_evaluator_->locate(points.x[k], hint);
            hint                   = loc.hint;
            oc                     = loc.cell;
            ref                    = old.reference_point(loc, cell_vertices(*old_mesh_, loc.cell), oc);
          }
        for (std::size_t d = points.first[k]; d < points.first[k + 1]; ++d)
          for (std::size_t v = 0; v < old_vectors.size(); ++v)
            result[v][points.dofs[d].first] = old_values.value(old.fe_index[oc], points.dofs[d].second, ref,
                                                               &old.dofs[old.offset[oc]], *old_vectors[v]);
      }
  }

  void RemeshTransfer::interpolate_generalised(const dealii::DoFHandler<2>                       &old_dof,
                                               const std::vector<const dealii::Vector<double> *> &old_vectors,
                                               const dealii::DoFHandler<2>                       &new_dof,
                                               std::vector<dealii::Vector<double>> &result) const
  {
    const std::vector<DofCell>                   old_cells    = cells_by_active_index(old_dof);
    const unsigned                               n_components = new_dof.get_fe_collection().n_components();
    std::vector<dealii::types::global_dof_index> old_dofs, new_dofs;
    for (const auto &cell : new_dof.active_cell_iterators())
      {
        const auto                                      &fe   = cell->get_fe();
        const auto                                      &unit = fe.get_generalized_support_points();
        std::vector<std::vector<dealii::Vector<double>>> values(
            old_vectors.size(),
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
        for (std::size_t v = 0; v < old_vectors.size(); ++v)
          {
            fe.convert_generalized_support_point_values_to_dof_values(values[v], local);
            for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
              result[v][new_dofs[i]] = local[i];
          }
      }
  }
} // namespace afd

namespace afd
{
  // ---------------------------------------------------------------- quadrature data

  namespace
  {
    /// ContractError unless a collection has one entry or one per element of `dof`.
    void check_collection_size(std::size_t size, const dealii::DoFHandler<2> &dof, const std::string &what)
    {
      const std::size_t n_fe = dof.get_fe_collection().size();
      if (size != 1 && size != n_fe)
        throw ContractError(what + "a mapping or quadrature collection of " + std::to_string(size) +
                            " entries for " + std::to_string(n_fe) + " elements (give 1 or one per element)");
    }

    /// The real quadrature points of every active cell of `dof`, by active cell index.
    std::vector<std::vector<Point>> quadrature_points(const dealii::DoFHandler<2>            &dof,
                                                      const dealii::hp::MappingCollection<2> &mapping,
                                                      const dealii::hp::QCollection<2>       &quadrature)
    {
      std::vector<std::vector<Point>> points(dof.get_triangulation().n_active_cells());
      dealii::hp::FEValues<2>         values(mapping, dof.get_fe_collection(), quadrature,
                                             dealii::update_quadrature_points);
      for (const auto &cell : dof.active_cell_iterators())
        {
          values.reinit(cell);
          const auto &fv = values.get_present_fe_values();
          for (const unsigned q : fv.quadrature_point_indices())
            points[cell->active_cell_index()].push_back(
                {fv.quadrature_point(q)[0], fv.quadrature_point(q)[1]});
        }
      return points;
    }

    /// The region of cell c of `mesh` (triangles, then quads).
    int cell_region(const Mesh &mesh, std::size_t c)
    {
      const std::size_t nt      = mesh.n_triangles();
      const auto       &regions = c < nt ? mesh.triangle_region : mesh.quad_region;
      const std::size_t i       = c < nt ? c : c - nt;
      return i < regions.size() ? regions[i] : 0;
    }
  } // namespace

  QuadratureData RemeshTransfer::transfer_point_data(const std::vector<std::vector<Point>> &old_points,
                                                     const QuadratureData &old_data, unsigned n_components,
                                                     const std::vector<std::vector<Point>> &new_points,
                                                     const PatchRecoveryOptions            &options) const
  {
    const std::string what = "RemeshTransfer::transfer_quadrature_data: ";
    if (!old_evaluator_)
      throw ContractError(what + "no remesh yet");
    if (n_components == 0)
      throw ContractError(what + "the data needs at least one component");
    const std::size_t n_old = old_mesh_->n_triangles() + old_mesh_->n_quads();
    const std::size_t n_new = mesh_->n_triangles() + mesh_->n_quads();
    if (old_points.size() != n_old || old_data.size() != n_old || new_points.size() != n_new)
      throw ContractError(what + std::to_string(old_data.size()) + " cells of data, " +
                          std::to_string(old_points.size()) + " / " + std::to_string(new_points.size()) +
                          " cells of old / new points for meshes of " + std::to_string(n_old) + " / " +
                          std::to_string(n_new) + " cells");
    CellPointField field;
    field.n_components = n_components;
    for (std::size_t c = 0; c < n_old; ++c)
      {
        if (old_data[c].size() != n_components * old_points[c].size())
          throw ContractError(what + "old cell " + std::to_string(c) + " has " +
                              std::to_string(old_data[c].size()) + " values for " +
                              std::to_string(old_points[c].size()) + " points of " +
                              std::to_string(n_components) + " components");
        field.add_cell(old_points[c], old_data[c]);
      }
    std::vector<Point> points;
    std::vector<int>   regions;
    for (std::size_t c = 0; c < n_new; ++c)
      for (const Point &p : new_points[c])
        {
          points.push_back(p);
          regions.push_back(cell_region(*mesh_, c));
        }
    const std::vector<double> values =
        transfer_point_field_by_region(*old_mesh_, field, points, regions, options);
    QuadratureData out(n_new);
    auto           next = values.begin();
    for (std::size_t c = 0; c < n_new; ++c)
      {
        const auto end = next + std::ptrdiff_t(n_components * new_points[c].size());
        out[c].assign(next, end);
        next = end;
      }
    return out;
  }

  QuadratureData RemeshTransfer::transfer_quadrature_data(
      const dealii::DoFHandler<2> &old_dof, const dealii::hp::MappingCollection<2> &old_mapping,
      const dealii::hp::QCollection<2> &old_quadrature, const QuadratureData &old_data, unsigned n_components,
      const dealii::DoFHandler<2> &new_dof, const dealii::hp::MappingCollection<2> &new_mapping,
      const dealii::hp::QCollection<2> &new_quadrature, const PatchRecoveryOptions &options) const
  {
    const std::string what = "RemeshTransfer::transfer_quadrature_data: ";
    if (!old_evaluator_)
      throw ContractError(what + "no remesh yet");
    if (old_dof.get_fe_collection().size() == 0 || !same_mesh(*old_mesh_, old_dof.get_triangulation()))
      throw ContractError(what + "the old DoFHandler is not on the old triangulation of the last remesh");
    check_new_handler(new_dof, new_mapping, what);
    check_collection_size(old_mapping.size(), old_dof, what);
    check_collection_size(old_quadrature.size(), old_dof, what);
    check_collection_size(new_quadrature.size(), new_dof, what);
    return transfer_point_data(quadrature_points(old_dof, old_mapping, old_quadrature), old_data,
                               n_components, quadrature_points(new_dof, new_mapping, new_quadrature),
                               options);
  }

  // ---------------------------------------------------------------- boundary conditions

  void RemeshTransfer::check_new_handler(const dealii::DoFHandler<2>            &dof,
                                         const dealii::hp::MappingCollection<2> &mapping,
                                         const std::string                      &what) const
  {
    // Before get_triangulation(): a handler without elements may have none.
    if (dof.get_fe_collection().size() == 0 || !mesh_ || !same_mesh(*mesh_, dof.get_triangulation()))
      throw ContractError(what + "the DoFHandler is not on the triangulation of the last mesh made");
    check_collection_size(mapping.size(), dof, what);
  }

  namespace
  {
    /// A fixity's prescribed value on an element of n components: value.x in
    /// component `first`, value.y in first + 1, 0 elsewhere.
    class FixityValue : public dealii::Function<2>
    {
    public:
      FixityValue(Point value, unsigned first, unsigned n_components)
          : dealii::Function<2>(n_components)
          , value_(value)
          , first_(first)
      {
      }
      double value(const dealii::Point<2> &, unsigned c) const override
      {
        return c == first_ ? value_.x : c == first_ + 1 ? value_.y : 0.0;
      }

    private:
      Point    value_;
      unsigned first_;
    };

    /// Whether a fixity fixes element component c (displacements at first, first + 1).
    bool fixes_component(const FixitySpec &f, unsigned c, unsigned first)
    {
      return (c == first && (f.components & fix_x)) || (c == first + 1 && (f.components & fix_y));
    }

    /// ContractError unless every fixed component is one of the element's n.
    void check_fixity_components(const std::vector<FixitySpec> &fixities, unsigned first, unsigned n)
    {
      for (const FixitySpec &f : fixities)
        if (((f.components & fix_x) && first >= n) || ((f.components & fix_y) && first + 1 >= n))
          throw ContractError(
              "RemeshTransfer::make_fixity_constraints: a fixity " +
              (f.point ? "at " + format_point(*f.point) : "of marker " + std::to_string(f.marker)) +
              " fixes " + ((f.components & fix_y) ? "y" : "x") + ", component " +
              std::to_string((f.components & fix_y) ? first + 1 : first) + ", but the element has " +
              std::to_string(n) + " component(s) (a scalar element takes x fixities only)");
    }

    /// The vertex of `mesh` nearest p (the node interpolate_analysis gives a point fixity).
    VertexId nearest_vertex(const Mesh &mesh, Point p)
    {
      VertexId best = 0;
      for (VertexId v = 1; v < mesh.n_vertices(); ++v)
        if (distance(mesh.points[v], p) < distance(mesh.points[best], p))
          best = v;
      return best;
    }

    /// Constrains the fixed components' dofs at triangulation vertex v (vertex dofs
    /// come first in a cell's numbering, dofs_per_vertex per vertex); dofs already
    /// constrained keep their constraint.
    void constrain_vertex(const dealii::DoFHandler<2> &dof, VertexId v, const FixitySpec &f, unsigned first,
                          dealii::AffineConstraints<double> &constraints)
    {
      for (const auto &cell : dof.active_cell_iterators())
        for (const unsigned k : cell->vertex_indices())
          {
            if (cell->vertex_index(k) != v)
              continue;
            const auto &fe = cell->get_fe();
            for (unsigned j = 0; j < fe.n_dofs_per_vertex(); ++j)
              {
                const unsigned c = fe.system_to_component_index(k * fe.n_dofs_per_vertex() + j).first;
                const auto     g = cell->vertex_dof_index(k, j, cell->active_fe_index());
                if (!fixes_component(f, c, first) || constraints.is_constrained(g))
                  continue;
                constraints.add_line(g);
                constraints.set_inhomogeneity(g, c == first ? f.value.x : f.value.y);
              }
          }
    }
  } // namespace

  void RemeshTransfer::make_fixity_constraints(const dealii::DoFHandler<2>            &dof,
                                               const dealii::hp::MappingCollection<2> &mapping,
                                               dealii::AffineConstraints<double>      &constraints,
                                               unsigned                                first_component) const
  {
    check_new_handler(dof, mapping, "RemeshTransfer::make_fixity_constraints: ");
    const unsigned n = dof.get_fe_collection().n_components();
    check_fixity_components(analysis_.fixities, first_component, n);
    for (const FixitySpec &f : analysis_.fixities)
      {
        if (f.point)
          {
            constrain_vertex(dof, nearest_vertex(*mesh_, *f.point), f, first_component, constraints);
            continue;
          }
        std::vector<bool> mask(n, false);
        for (unsigned c = 0; c < n; ++c)
          mask[c] = fixes_component(f, c, first_component);
        const FixityValue                                                 value(f.value, first_component, n);
        std::map<dealii::types::boundary_id, const dealii::Function<2> *> boundary{
            {dealii::types::boundary_id(f.marker), &value}};
        dealii::VectorTools::interpolate_boundary_values(mapping, dof, boundary, constraints,
                                                         dealii::ComponentMask(mask));
      }
  }

  // ---------------------------------------------------------------- loads

  std::map<int, Point> unit_weight_body_forces(const AnalysisInput &analysis)
  {
    std::map<int, Point> out;
    for (const MaterialSpec &m : analysis.materials)
      {
        const auto props = nlohmann::json::parse(m.properties_json, nullptr, false);
        if (!props.is_object() || !props.contains("gamma"))
          continue;
        if (!props["gamma"].is_number())
          throw InputError("material \"" + m.name + "\" of region " + std::to_string(m.region) +
                           ": \"gamma\" (unit weight) must be a number");
        out[m.region] = Point{0.0, -props["gamma"].get<double>()};
      }
    return out;
  }

  namespace
  {
    using dealii::types::global_dof_index;

    dealii::Tensor<1, 2> tensor1(Point p)
    {
      dealii::Tensor<1, 2> t;
      t[0] = p.x, t[1] = p.y;
      return t;
    }

    /// ∫ N_i · b over the cells of each material with a body force b.
    void add_body_forces(const dealii::DoFHandler<2> &dof, const dealii::hp::MappingCollection<2> &mapping,
                         const dealii::hp::QCollection<2> &quadrature,
                         const std::map<int, Point> &body_forces, unsigned first,
                         dealii::Vector<double> &load)
    {
      dealii::hp::FEValues<2>                  values(mapping, dof.get_fe_collection(), quadrature,
                                                      dealii::update_values | dealii::update_JxW_values);
      const dealii::FEValuesExtractors::Vector u(first);
      std::vector<global_dof_index>            dofs;
      for (const auto &cell : dof.active_cell_iterators())
        {
          const auto body = body_forces.find(int(cell->material_id()));
          if (body == body_forces.end())
            continue;
          values.reinit(cell);
          const auto &fv = values.get_present_fe_values();
          dofs.resize(fv.dofs_per_cell);
          cell->get_dof_indices(dofs);
          for (const unsigned q : fv.quadrature_point_indices())
            for (unsigned i = 0; i < fv.dofs_per_cell; ++i)
              load[dofs[i]] += (fv[u].value(i, q) * tensor1(body->second)) * fv.JxW(q);
        }
    }

    /// ∫ N_i · t over the boundary faces of the loaded mesh edges, t linear along each
    /// face between the traction at its ends (LoadedEdge).
    void add_tractions(const dealii::DoFHandler<2> &dof, const dealii::hp::MappingCollection<2> &mapping,
                       const dealii::hp::QCollection<1> &face_quadrature, const Mesh &mesh,
                       const std::vector<LoadedEdge> &edges, unsigned first, dealii::Vector<double> &load)
    {
      std::unordered_multimap<std::uint64_t, const LoadedEdge *> by_edge;
      for (const LoadedEdge &e : edges)
        by_edge.emplace(edge_key(e.nodes[0], e.nodes[1]), &e);
      dealii::hp::FEFaceValues<2>              values(mapping, dof.get_fe_collection(), face_quadrature,
                                                      dealii::update_values | dealii::update_quadrature_points |
                                                          dealii::update_JxW_values);
      const dealii::FEValuesExtractors::Vector u(first);
      std::vector<global_dof_index>            dofs;
      for (const auto &cell : dof.active_cell_iterators())
        for (const unsigned f : cell->face_indices())
          {
            if (!cell->face(f)->at_boundary())
              continue;
            const auto range =
                by_edge.equal_range(edge_key(cell->face(f)->vertex_index(0), cell->face(f)->vertex_index(1)));
            if (range.first == range.second)
              continue;
            values.reinit(cell, f);
            const auto &fv = values.get_present_fe_values();
            dofs.resize(fv.dofs_per_cell);
            cell->get_dof_indices(dofs);
            for (auto it = range.first; it != range.second; ++it)
              {
                const LoadedEdge &e = *it->second;
                const Point       a = mesh.points[e.nodes[0]], ab = mesh.points[e.nodes[1]] - a;
                for (const unsigned q : fv.quadrature_point_indices())
                  {
                    const Point  x = {fv.quadrature_point(q)[0], fv.quadrature_point(q)[1]};
                    const double s = dot(x - a, ab) / dot(ab, ab);
                    const auto   t = tensor1(e.traction_a + s * (e.traction_b - e.traction_a));
                    for (unsigned i = 0; i < fv.dofs_per_cell; ++i)
                      load[dofs[i]] += (fv[u].value(i, q) * t) * fv.JxW(q);
                  }
              }
          }
    }
  } // namespace

  void RemeshTransfer::assemble_loads(const dealii::DoFHandler<2>            &dof,
                                      const dealii::hp::MappingCollection<2> &mapping,
                                      const dealii::hp::QCollection<2>       &quadrature,
                                      const dealii::hp::QCollection<1>       &face_quadrature,
                                      const std::map<int, Point> &body_forces, dealii::Vector<double> &rhs,
                                      unsigned first_component) const
  {
    const std::string what = "RemeshTransfer::assemble_loads: ";
    check_new_handler(dof, mapping, what);
    check_collection_size(quadrature.size(), dof, what);
    check_collection_size(face_quadrature.size(), dof, what);
    const unsigned n = dof.get_fe_collection().n_components();
    if (first_component + 2 > n)
      throw ContractError(what + "displacements are components " + std::to_string(first_component) + " and " +
                          std::to_string(first_component + 1) + ", but the element has " + std::to_string(n));
    if (rhs.size() != dof.n_dofs())
      throw ContractError(what + "the load vector has " + std::to_string(rhs.size()) + " entries for " +
                          std::to_string(dof.n_dofs()) + " degrees of freedom");
    const AnalysisModel    model = interpolate_analysis(*mesh_, domain(), analysis_);
    dealii::Vector<double> load(dof.n_dofs());
    add_body_forces(dof, mapping, quadrature, body_forces, first_component, load);
    add_tractions(dof, mapping, face_quadrature, *mesh_, model.loaded_edges, first_component, load);
    // Point loads: F·N_i at the point, located as the transfer locates support points.
    const std::vector<DofCell>      cells = cells_by_active_index(dof);
    std::unique_ptr<FieldEvaluator> locator;
    std::vector<global_dof_index>   dofs;
    for (const LoadSpec &l : analysis_.loads)
      {
        if (!l.point)
          continue;
        if (!locator)
          locator = std::make_unique<FieldEvaluator>(*mesh_);
        const CellLocation     loc  = locator->locate(*l.point);
        const DofCell         &cell = cells[loc.cell];
        const dealii::Point<2> ref  = reference_point(loc, cell_vertices(*mesh_, loc.cell), cell);
        const auto            &fe   = cell->get_fe();
        dofs.resize(fe.n_dofs_per_cell());
        cell->get_dof_indices(dofs);
        for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
          {
            const unsigned c = fe.system_to_component_index(i).first;
            if (c == first_component || c == first_component + 1)
              load[dofs[i]] += (c == first_component ? l.force.x : l.force.y) * fe.shape_value(i, ref);
          }
      }
    rhs += load;
  }
} // namespace afd
