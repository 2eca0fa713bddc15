// Stage 7 of Figure 1, output side: an SVG picture of the mesh.
//
// Specificities of this implementation:
// - One <path> per colour class (region, or f_T bin of quality.h's histogram), one
//   for all mesh edges and one per boundary marker, rather than one element per
//   triangle: a 100k-triangle picture stays a few MB and renders in a second.
// - Coordinates are mapped to pixels here (y flipped so that y points up) rather
//   than with an SVG transform, so the legend text is not mirrored and 2 decimals
//   of a pixel suffice.
// - Line widths follow the mean edge length on screen, so both coarse and fine
//   meshes show their edges without drowning the fill.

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

    /// Pixels with 2 decimals, without printf: a 100k-triangle picture has a million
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
  } // namespace

  void write_svg(const Mesh &mesh, const std::string &path, const SvgOptions &options)
  {
    std::ofstream out(path, std::ios::binary);
    Location      loc;
    loc.file = path;
    if (!out)
      throw OptionError("cannot open the output file for writing (does the directory exist?)", loc);
    if (!(options.width_px >= 100.0 && options.width_px <= 100000.0))
      throw OptionError("the SVG width must lie in [100, 100000] pixels", loc);

    const std::size_t n_triangles = mesh.n_triangles();
    BoundingBox       box;
    for (const Point &p : mesh.points)
      box.add(p);
    if (box.empty())
      box.add({0, 0});

    const double legend_w = options.legend ? 190.0 : 0.0;
    const double margin   = 20.0;
    const double draw_w   = options.width_px - legend_w - 2 * margin;
    const double extent   = std::max(box.width(), box.height());
    const double scale    = draw_w / (box.width() > 0 ? box.width() : extent > 0 ? extent : 1.0);
    double       height   = box.height() * scale + 2 * margin;

    auto X = [&](Point p) { return margin + (p.x - box.lo.x) * scale; };
    auto Y = [&](Point p) { return margin + (box.hi.y - p.y) * scale; }; // y up
    char buf[64];
    auto move_line = [&](std::string &d, char op, Point p) {
      d += op;
      append_px(d, X(p));
      d += ' ';
      append_px(d, Y(p));
    };

    // Colour classes.
    std::vector<int> regions;
    for (std::size_t t = 0; t < n_triangles; ++t)
      regions.push_back(t < mesh.triangle_region.size() ? mesh.triangle_region[t] : 0);
    const std::size_t n_quads = mesh.n_quads();
    for (std::size_t q = 0; q < n_quads; ++q)
      regions.push_back(q < mesh.quad_region.size() ? mesh.quad_region[q] : 0);
    std::vector<int> region_ids = regions;
    std::sort(region_ids.begin(), region_ids.end());
    region_ids.erase(std::unique(region_ids.begin(), region_ids.end()), region_ids.end());

    const bool               by_quality = options.colour == SvgOptions::Colour::quality;
    const std::size_t        n_classes  = by_quality ? n_quality_bins : region_ids.size();
    std::vector<std::string> fill(n_classes);
    std::vector<std::size_t> count(n_classes, 0);
    for (std::size_t t = 0; t < n_triangles; ++t)
      {
        const auto  id = static_cast<TriangleId>(t);
        std::size_t c  = 0;
        if (by_quality)
          {
            // eq. (8), binned as QualityReport::histogram.
            const double f = triangle_quality(mesh.vertex(id, 0), mesh.vertex(id, 1), mesh.vertex(id, 2));
            c              = static_cast<std::size_t>(
                std::clamp(std::isfinite(f) ? std::floor(f * 10.0) : 10.0, 0.0, 10.0));
          }
        else
          c = static_cast<std::size_t>(std::lower_bound(region_ids.begin(), region_ids.end(), regions[t]) -
                                       region_ids.begin());
        ++count[c];
        move_line(fill[c], 'M', mesh.vertex(id, 0));
        move_line(fill[c], 'L', mesh.vertex(id, 1));
        move_line(fill[c], 'L', mesh.vertex(id, 2));
        fill[c] += 'Z';
      }
    for (std::size_t q = 0; q < n_quads; ++q)
      {
        const VertexId *v = &mesh.quads[4 * q];
        std::size_t     c = 0;
        if (by_quality)
          {
            // eq. (7), on the f_T scale by equal angle deviation: f_Q/2 = f_T/√3.
            const double f =
                quad_quality(mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]]) *
                (0.5 * 1.7320508075688772);
            c = static_cast<std::size_t>(
                std::clamp(std::isfinite(f) ? std::floor(f * 10.0) : 10.0, 0.0, 10.0));
          }
        else
          c = static_cast<std::size_t>(
              std::lower_bound(region_ids.begin(), region_ids.end(), regions[n_triangles + q]) -
              region_ids.begin());
        ++count[c];
        move_line(fill[c], 'M', mesh.points[v[0]]);
        for (int k = 1; k < 4; ++k)
          move_line(fill[c], 'L', mesh.points[v[k]]);
        fill[c] += 'Z';
      }

    // Unique mesh edges, and their mean length on screen for the line widths.
    std::vector<std::pair<VertexId, VertexId>> edges;
    edges.reserve(mesh.triangles.size() + mesh.quads.size());
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
      {
        const VertexId a = mesh.triangles[i], b = mesh.triangles[i % 3 == 2 ? i - 2 : i + 1];
        edges.emplace_back(std::min(a, b), std::max(a, b));
      }
    for (std::size_t i = 0; i < mesh.quads.size(); ++i)
      {
        const VertexId a = mesh.quads[i], b = mesh.quads[i % 4 == 3 ? i - 3 : i + 1];
        edges.emplace_back(std::min(a, b), std::max(a, b));
      }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    double mean_px = 0.0;
    for (const auto &e : edges)
      mean_px += distance(mesh.points[e.first], mesh.points[e.second]) * scale;
    mean_px            = edges.empty() ? 10.0 : mean_px / edges.size();
    const double thin  = std::clamp(0.08 * mean_px, 0.05, 0.8);
    const double thick = std::clamp(4.0 * thin, 1.8, 3.0);

    std::string edge_path;
    edge_path.reserve(edges.size() * 28);
    for (const auto &e : edges)
      {
        move_line(edge_path, 'M', mesh.points[e.first]);
        move_line(edge_path, 'L', mesh.points[e.second]);
      }

    std::vector<int> markers;
    for (const BoundaryEdge &e : mesh.boundary_edges)
      markers.push_back(e.marker);
    std::sort(markers.begin(), markers.end());
    markers.erase(std::unique(markers.begin(), markers.end()), markers.end());
    std::vector<std::string> marker_path(markers.size());
    for (const BoundaryEdge &e : mesh.boundary_edges)
      {
        std::string &d =
            marker_path[std::lower_bound(markers.begin(), markers.end(), e.marker) - markers.begin()];
        move_line(d, 'M', mesh.points[e.a]);
        move_line(d, 'L', mesh.points[e.b]);
      }
    auto marker_colour = [&](std::size_t i) -> std::string {
      // Unmarked segments (interfaces, plain boundary) in dark grey; markers in colour.
      if (markers[i] == 0)
        return "#333333";
      const std::size_t first_nonzero = markers[0] == 0 ? 1 : 0;
      return marker_palette[(i - first_nonzero) % (sizeof marker_palette / sizeof *marker_palette)];
    };
    auto class_colour = [&](std::size_t c) -> std::string {
      return by_quality ? quality_colour(static_cast<int>(c))
                        : region_palette[c % (sizeof region_palette / sizeof *region_palette)];
    };

    // Legend entries: colour classes present, then markers.
    std::string legend;
    double      ly = margin;
    if (options.legend)
      {
        const double lx   = options.width_px - legend_w + 10.0;
        auto         text = [&](double x, double y, const std::string &s, bool bold = false) {
          std::snprintf(buf, sizeof buf, "<text x=\"%.1f\" y=\"%.1f\"", x, y);
          legend += buf;
          legend += bold ? " font-weight=\"bold\">" : ">";
          legend += escape(s) + "</text>\n";
        };
        text(lx, ly + 12,
             by_quality ? (n_quads > 0 ? "f_T (8); quads \u221a3/2\u00b7f_Q (7)" : "quality f_T (eq. 8)")
                        : "regions",
             true);
        ly += 20;
        for (std::size_t c = 0; c < n_classes; ++c)
          {
            if (count[c] == 0)
              continue;
            std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"%.1f\" width=\"14\" height=\"14\" fill=\"",
                          lx, ly);
            legend += buf + class_colour(c) + "\" stroke=\"#333\" stroke-width=\"0.5\"/>\n";
            std::string label;
            if (by_quality)
              {
                char range[64];
                if (c < 10)
                  std::snprintf(range, sizeof range, "%.1f-%.1f (60\xC2\xB1%.0f\xC2\xB0)", c / 10.0,
                                (c + 1) / 10.0, equivalent_angle_deviation_deg((c + 1) / 10.0, 3));
                else
                  std::snprintf(range, sizeof range, "\xE2\x89\xA5 1.0");
                label = range;
              }
            else
              label = "region " + std::to_string(region_ids[c]);
            text(lx + 20, ly + 11, label + ": " + std::to_string(count[c]));
            ly += 18;
          }
        if (!markers.empty())
          {
            ly += 8;
            text(lx, ly + 12, "boundary markers", true);
            ly += 20;
            for (std::size_t i = 0; i < markers.size(); ++i)
              {
                std::snprintf(buf, sizeof buf,
                              "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"", lx, ly + 7,
                              lx + 14, ly + 7);
                legend += buf + marker_colour(i) + "\" stroke-width=\"3\"/>\n";
                text(lx + 20, ly + 11, "marker " + std::to_string(markers[i]));
                ly += 18;
              }
          }
        height = std::max(height, ly + margin);
      }

    std::string s;
    s.reserve(edge_path.size() + 64 * n_triangles + 4096);
    std::snprintf(buf, sizeof buf, "%.0f", options.width_px);
    const std::string w = buf;
    std::snprintf(buf, sizeof buf, "%.0f", std::ceil(height));
    const std::string h = buf;
    s += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + w + "\" height=\"" + h +
         "\" viewBox=\"0 0 " + w + " " + h + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
    s += "<title>afdmesh: " + std::to_string(mesh.n_vertices()) + " vertices, " +
         std::to_string(n_triangles) + " triangles, " + std::to_string(n_quads) + " quads</title>\n";
    s += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    // Paths are cut into pieces of at most ~1 MB at a move-to: librsvg (libxml2)
    // refuses attribute values over 10 MB, which a mesh of ~150k triangles reaches.
    auto add_path = [&](const std::string &attributes, const std::string &d) {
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
    };
    for (std::size_t c = 0; c < n_classes; ++c)
      if (!fill[c].empty())
        add_path("fill=\"" + class_colour(c) + "\" stroke=\"none\"", fill[c]);
    std::snprintf(buf, sizeof buf, "%.3f", thin);
    add_path("fill=\"none\" stroke=\"#444444\" stroke-width=\"" + std::string(buf) +
                 "\" stroke-linecap=\"round\"",
             edge_path);
    std::snprintf(buf, sizeof buf, "%.3f", thick);
    const std::string thick_s = buf;
    for (std::size_t i = 0; i < markers.size(); ++i)
      add_path("fill=\"none\" stroke=\"" + marker_colour(i) + "\" stroke-width=\"" + thick_s +
                   "\" stroke-linecap=\"round\"",
               marker_path[i]);
    s += legend;
    s += "</svg>\n";

    out.write(s.data(), static_cast<std::streamsize>(s.size()));
    out.close();
    if (!out)
      throw OptionError("writing the output file failed (disk full?)", loc);
  }
} // namespace afd
