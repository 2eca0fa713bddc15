// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Output: an SVG picture of the mesh.
//
// Specificities of this implementation:
// - One <path> per colour class (region, or f_T bin of quality.h's histogram), one
//   for all mesh edges and one per boundary marker, rather than one element per
//   triangle, so that a picture of a large mesh stays small and quick to render.
// - Coordinates are mapped to pixels here (y flipped so that y points up) rather
//   than with an SVG transform, so the legend text is not mirrored and 2 decimals
//   of a pixel suffice.
// - Line widths follow the mean edge length on screen, so both coarse and fine
//   meshes show their edges without drowning the fill.

#include "io/output.h"

#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/pipeline/quality.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

namespace afd
{
  namespace
  {
    using namespace io_detail;

    // ColorBrewer Set3 (light, qualitative) for regions, Dark2 for markers.
    const char *const region_palette[] = {"#8dd3c7", "#ffffb3", "#bebada", "#fb8072", "#80b1d3", "#fdb462",
                                          "#b3de69", "#fccde5", "#d9d9d9", "#bc80bd", "#ccebc5", "#ffed6f"};
    const char *const marker_palette[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a",
                                          "#66a61e", "#e6ab02", "#a6761d", "#1f78b4"};
    constexpr int     n_quality_bins   = 11; // as QualityReport::histogram

    /// Green (f_T = 0, equilateral) → yellow → red (f_T ≥ 1, about 60° ± 35°).
    std::string quality_colour(int bin)
    {
      const double t    = std::min(1.0, bin / 10.0);
      const double g[3] = {26, 152, 80}, y[3] = {254, 224, 139}, r[3] = {215, 48, 39};
      double       c[3];
      for (int k = 0; k < 3; ++k)
        c[k] = t < 0.5 ? g[k] + (y[k] - g[k]) * 2 * t : y[k] + (r[k] - y[k]) * (2 * t - 1);
      char buf[8];
      std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(c[0]), static_cast<int>(c[1]),
                    static_cast<int>(c[2]));
      return buf;
    }

    /// Pixels with 2 decimals, without printf: a large picture has millions of
    /// coordinates.
    void append_px(std::string &d, double v)
    {
      long long k = std::llround(v * 100.0);
      if (k < 0)
        {
          d += '-';
          k = -k;
        }
      char       buf[24];
      const auto r = std::to_chars(buf, buf + sizeof buf, k / 100);
      d.append(buf, static_cast<std::size_t>(r.ptr - buf));
      d += '.';
      d += static_cast<char>('0' + (k / 10) % 10);
      d += static_cast<char>('0' + k % 10);
    }

    std::string escape(const std::string &s)
    {
      std::string out;
      for (char c : s)
        switch (c)
          {
          case '<':
            out += "&lt;";
            break;
          case '>':
            out += "&gt;";
            break;
          case '&':
            out += "&amp;";
            break;
          case '"':
            out += "&quot;";
            break;
          default:
            out += c;
          }
      return out;
    }

    /// The picture of one mesh: the pixel mapping, then one member function per part of
    /// the document (fills, edges, markers, legend), put together by document().
    class SvgPicture
    {
    public:
      SvgPicture(const Mesh &mesh, const SvgOptions &options)
          : mesh_(mesh)
          , options_(options)
          , n_triangles_(mesh.n_triangles())
          , n_quads_(mesh.n_quads())
          , legend_w_(options.legend ? 190.0 : 0.0)
          , by_quality_(options.colour == SvgOptions::Colour::quality)
      {
        for (const Point &p : mesh.points)
          box_.add(p);
        if (box_.empty())
          box_.add({0, 0});
        const double draw_w = options.width_px - legend_w_ - 2 * margin_;
        const double extent = std::max(box_.width(), box_.height());
        scale_              = draw_w / (box_.width() > 0 ? box_.width() : extent > 0 ? extent : 1.0);
        height_             = box_.height() * scale_ + 2 * margin_;
      }

      /// The whole SVG document.
      std::string document()
      {
        collect_fills();
        collect_edges();
        collect_marker_paths();
        const std::string legend = options_.legend ? make_legend() : std::string();
        return assemble(legend);
      }

    private:
      double X(Point p) const { return margin_ + (p.x - box_.lo.x) * scale_; }
      double Y(Point p) const { return margin_ + (box_.hi.y - p.y) * scale_; } // y up

      void move_line(std::string &d, char op, Point p) const
      {
        d += op;
        append_px(d, X(p));
        d += ' ';
        append_px(d, Y(p));
      }

      /// The colour class of a shape factor on the f_T scale: its tenth, at most 10.
      static std::size_t quality_bin(double f)
      {
        return static_cast<std::size_t>(
            std::clamp(std::isfinite(f) ? std::floor(f * 10.0) : 10.0, 0.0, 10.0));
      }

      /// The class of each element (region, or f_T bin) and one fill path per class.
      void collect_fills()
      {
        const std::vector<int> regions = cell_regions(mesh_);
        region_ids_                    = sorted_distinct(regions);
        const std::size_t n_classes    = by_quality_ ? n_quality_bins : region_ids_.size();
        fill_.assign(n_classes, std::string());
        count_.assign(n_classes, 0);
        auto region_class = [&](int region) {
          return static_cast<std::size_t>(std::lower_bound(region_ids_.begin(), region_ids_.end(), region) -
                                          region_ids_.begin());
        };
        for (std::size_t t = 0; t < n_triangles_; ++t)
          {
            const auto id = static_cast<TriangleId>(t);
            // eq. (8), binned as QualityReport::histogram.
            const std::size_t c = by_quality_
                                      ? quality_bin(triangle_quality(mesh_.vertex(id, 0), mesh_.vertex(id, 1),
                                                                     mesh_.vertex(id, 2)))
                                      : region_class(regions[t]);
            ++count_[c];
            move_line(fill_[c], 'M', mesh_.vertex(id, 0));
            move_line(fill_[c], 'L', mesh_.vertex(id, 1));
            move_line(fill_[c], 'L', mesh_.vertex(id, 2));
            fill_[c] += 'Z';
          }
        for (std::size_t q = 0; q < n_quads_; ++q)
          {
            const VertexId *v = &mesh_.quads[4 * q];
            // eq. (7), on the f_T scale by equal angle deviation: f_Q/2 = f_T/√3.
            const std::size_t c = by_quality_
                                      ? quality_bin(quad_quality(mesh_.points[v[0]], mesh_.points[v[1]],
                                                                 mesh_.points[v[2]], mesh_.points[v[3]]) *
                                                    (0.5 * 1.7320508075688772))
                                      : region_class(regions[n_triangles_ + q]);
            ++count_[c];
            move_line(fill_[c], 'M', mesh_.points[v[0]]);
            for (int k = 1; k < 4; ++k)
              move_line(fill_[c], 'L', mesh_.points[v[k]]);
            fill_[c] += 'Z';
          }
      }

      /// Unique mesh edges as one path, and the line widths from their mean length on
      /// screen.
      void collect_edges()
      {
        std::vector<std::pair<VertexId, VertexId>> edges = sorted_element_edges(mesh_);
        edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
        double mean_px = 0.0;
        for (const auto &e : edges)
          mean_px += distance(mesh_.points[e.first], mesh_.points[e.second]) * scale_;
        mean_px = edges.empty() ? 10.0 : mean_px / edges.size();
        thin_   = std::clamp(0.08 * mean_px, 0.05, 0.8);
        thick_  = std::clamp(4.0 * thin_, 1.8, 3.0);
        edge_path_.reserve(edges.size() * 28);
        for (const auto &e : edges)
          {
            move_line(edge_path_, 'M', mesh_.points[e.first]);
            move_line(edge_path_, 'L', mesh_.points[e.second]);
          }
      }

      /// One path per boundary marker.
      void collect_marker_paths()
      {
        std::vector<int> markers;
        for (const BoundaryEdge &e : mesh_.boundary_edges)
          markers.push_back(e.marker);
        markers_ = sorted_distinct(markers);
        marker_path_.assign(markers_.size(), std::string());
        for (const BoundaryEdge &e : mesh_.boundary_edges)
          {
            std::string &d =
                marker_path_[std::lower_bound(markers_.begin(), markers_.end(), e.marker) - markers_.begin()];
            move_line(d, 'M', mesh_.points[e.a]);
            move_line(d, 'L', mesh_.points[e.b]);
          }
      }

      std::string marker_colour(std::size_t i) const
      {
        // Unmarked segments (interfaces, plain boundary) in dark grey; markers in colour.
        if (markers_[i] == 0)
          return "#333333";
        const std::size_t first_nonzero = markers_[0] == 0 ? 1 : 0;
        return marker_palette[(i - first_nonzero) % (sizeof marker_palette / sizeof *marker_palette)];
      }

      std::string class_colour(std::size_t c) const
      {
        return by_quality_ ? quality_colour(static_cast<int>(c))
                           : region_palette[c % (sizeof region_palette / sizeof *region_palette)];
      }

      /// The label of colour class c in the legend.
      std::string class_label(std::size_t c) const
      {
        if (!by_quality_)
          return "region " + std::to_string(region_ids_[c]);
        char range[64];
        if (c < 10)
          std::snprintf(range, sizeof range, "%.1f-%.1f (60\xC2\xB1%.0f\xC2\xB0)", c / 10.0, (c + 1) / 10.0,
                        equivalent_angle_deviation_deg((c + 1) / 10.0, 3));
        else
          std::snprintf(range, sizeof range, "\xE2\x89\xA5 1.0");
        return range;
      }

      /// Legend entries: colour classes present, then markers; grows the height to fit.
      std::string make_legend()
      {
        std::string  legend;
        char         buf[64];
        double       ly   = margin_;
        const double lx   = options_.width_px - legend_w_ + 10.0;
        auto         text = [&](double x, double y, const std::string &s, bool bold = false) {
          std::snprintf(buf, sizeof buf, "<text x=\"%.1f\" y=\"%.1f\"", x, y);
          legend += buf;
          legend += bold ? " font-weight=\"bold\">" : ">";
          legend += escape(s) + "</text>\n";
        };
        text(lx, ly + 12,
             by_quality_ ? (n_quads_ > 0 ? "f_T (8); quads \u221a3/2\u00b7f_Q (7)" : "quality f_T (eq. 8)")
                         : "regions",
             true);
        ly += 20;
        for (std::size_t c = 0; c < fill_.size(); ++c)
          {
            if (count_[c] == 0)
              continue;
            std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"%.1f\" width=\"14\" height=\"14\" fill=\"",
                          lx, ly);
            legend += buf + class_colour(c) + "\" stroke=\"#333\" stroke-width=\"0.5\"/>\n";
            text(lx + 20, ly + 11, class_label(c) + ": " + std::to_string(count_[c]));
            ly += 18;
          }
        if (!markers_.empty())
          {
            ly += 8;
            text(lx, ly + 12, "boundary markers", true);
            ly += 20;
            for (std::size_t i = 0; i < markers_.size(); ++i)
              {
                std::snprintf(buf, sizeof buf,
                              "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"", lx, ly + 7,
                              lx + 14, ly + 7);
                legend += buf + marker_colour(i) + "\" stroke-width=\"3\"/>\n";
                text(lx + 20, ly + 11, "marker " + std::to_string(markers_[i]));
                ly += 18;
              }
          }
        height_ = std::max(height_, ly + margin_);
        return legend;
      }

      /// The header, the paths and the legend.
      std::string assemble(const std::string &legend) const
      {
        char        buf[64];
        std::string s;
        s.reserve(edge_path_.size() + 64 * n_triangles_ + 4096);
        std::snprintf(buf, sizeof buf, "%.0f", options_.width_px);
        const std::string w = buf;
        std::snprintf(buf, sizeof buf, "%.0f", std::ceil(height_));
        const std::string h = buf;
        s += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + w + "\" height=\"" + h +
             "\" viewBox=\"0 0 " + w + " " + h + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
        s += "<title>afdmesh: " + std::to_string(mesh_.n_vertices()) + " vertices, " +
             std::to_string(n_triangles_) + " triangles, " + std::to_string(n_quads_) + " quads</title>\n";
        s += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
        for (std::size_t c = 0; c < fill_.size(); ++c)
          if (!fill_[c].empty())
            add_path(s, "fill=\"" + class_colour(c) + "\" stroke=\"none\"", fill_[c]);
        std::snprintf(buf, sizeof buf, "%.3f", thin_);
        add_path(s,
                 "fill=\"none\" stroke=\"#444444\" stroke-width=\"" + std::string(buf) +
                     "\" stroke-linecap=\"round\"",
                 edge_path_);
        std::snprintf(buf, sizeof buf, "%.3f", thick_);
        const std::string thick_s = buf;
        for (std::size_t i = 0; i < markers_.size(); ++i)
          add_path(s,
                   "fill=\"none\" stroke=\"" + marker_colour(i) + "\" stroke-width=\"" + thick_s +
                       "\" stroke-linecap=\"round\"",
                   marker_path_[i]);
        s += legend;
        s += "</svg>\n";
        return s;
      }

      /// Appends <path> elements for d, cut into pieces of at most ~1 MB at a move-to:
      /// librsvg (libxml2) refuses attribute values over 10 MB, which the
      /// edge path of a large mesh exceeds.
      static void add_path(std::string &s, const std::string &attributes, const std::string &d)
      {
        constexpr std::size_t piece = 1 << 20;
        for (std::size_t begin = 0; begin < d.size();)
          {
            std::size_t end = begin + piece < d.size() ? d.find('M', begin + piece) : std::string::npos;
            if (end == std::string::npos)
              end = d.size();
            s += "<path " + attributes + " d=\"";
            s.append(d, begin, end - begin);
            s += "\"/>\n";
            begin = end;
          }
      }

      static constexpr double  margin_ = 20.0;
      const Mesh              &mesh_;
      const SvgOptions        &options_;
      const std::size_t        n_triangles_, n_quads_;
      const double             legend_w_;
      const bool               by_quality_;
      BoundingBox              box_;
      double                   scale_ = 1.0, height_ = 0.0;
      std::vector<int>         region_ids_;
      std::vector<std::string> fill_; ///< one path per colour class
      std::vector<std::size_t> count_;
      std::string              edge_path_;
      double                   thin_ = 0.0, thick_ = 0.0;
      std::vector<int>         markers_;
      std::vector<std::string> marker_path_;
    };
  } // namespace

  void write_svg(const Mesh &mesh, const std::string &path, const SvgOptions &options)
  {
    std::ofstream out = open_output(path);
    if (!(options.width_px >= 100.0 && options.width_px <= 100000.0))
      throw OptionError("the SVG width must lie in [100, 100000] pixels", file_location(path));
    write_and_close(out, SvgPicture(mesh, options).document(), path);
  }
} // namespace afd
