// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Pieces the checker's files share (private to mesher/src/check): the message report
// with a cap per category, the scale of the curve tolerance, and the checks on a
// triangle mesh that check_mesh and the mixed-mesh check both run.
#pragma once

#include <afd/check/mesh_check.h>
#include <afd/core/mesh.h>
#include <afd/domain/geometry.h>

#include <string>
#include <vector>

namespace afd
{
  namespace check_detail
  {
    /// Collects messages, at most `cap` per category, then a count of the rest.
    class Report
    {
    public:
      explicit Report(std::vector<std::string> &out)
          : out_(out)
      {
      }

      template <class F> void add(int category, F &&make_message)
      {
        if (category >= static_cast<int>(counts_.size()))
          counts_.resize(category + 1, 0);
        if (counts_[category]++ < cap_)
          out_.push_back(make_message());
      }

      void finish(const std::vector<std::string> &names)
      {
        for (std::size_t c = 0; c < counts_.size(); ++c)
          if (counts_[c] > cap_)
            out_.push_back("... and " + std::to_string(counts_[c] - cap_) + " more " +
                           (c < names.size() ? names[c] : std::string("other")) + " problems");
      }

      std::size_t count(int category) const
      {
        return category < static_cast<int>(counts_.size()) ? counts_[category] : 0;
      }

    private:
      std::vector<std::string> &out_;
      std::vector<std::size_t>  counts_;
      std::size_t               cap_ = 10;
    };

    /// What every check run holds: the mesh, domain and options it checks, and the
    /// messages found so far with the Report that caps them. Check classes derive
    /// from it (it refers to its own members, so it is neither copied nor moved).
    class CheckState
    {
    protected:
      CheckState(const Mesh &mesh, const Domain &domain, const MeshCheckOptions &options)
          : mesh_(mesh)
          , domain_(domain)
          , options_(options)
          , report_(problems_)
      {
      }
      CheckState(const CheckState &)            = delete;
      CheckState &operator=(const CheckState &) = delete;

      const Mesh              &mesh_;
      const Domain            &domain_;
      const MeshCheckOptions  &options_;
      std::vector<std::string> problems_;
      Report                   report_;
    };

    /// The scale of curve_tolerance for segment s: its length or its ends' magnitude.
    double curve_scale(const Domain &domain, SegmentId s);

    /// Every check of a mesh made of triangles only (array sizes, indices, orientation,
    /// edges and neighbours, hanging nodes, input points and segments, mesh boundary,
    /// regions, area, Euler characteristic, curved segments); one message per problem.
    std::vector<std::string> check_triangles(const Mesh &mesh, const Domain &domain,
                                             const MeshCheckOptions &options);
  } // namespace check_detail
} // namespace afd
