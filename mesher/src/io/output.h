// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Pieces the writers share (private to mesher/src/io): opening and closing an output
// file with typed errors, numbers in shortest round-trip form, and what each writer
// reads off every cell (region, order, edges).
#pragma once

#include <afd/core/errors.h>
#include <afd/core/mesh.h>
#include <afd/core/topology.h>

#include "core/parallel.h"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace afd
{
  namespace io_detail
  {
    /// The Location of an output file, for messages.
    inline Location file_location(const std::string &path)
    {
      Location loc;
      loc.file = path;
      return loc;
    }

    /// `path` opened for writing (binary); an OptionError when it cannot be. `what`
    /// names the file in the message ("output file", "report file").
    inline std::ofstream open_output(const std::string &path, const std::string &what = "output file")
    {
      std::ofstream out(path, std::ios::binary);
      if (!out)
        throw OptionError("cannot open the " + what + " for writing (does the directory exist?)",
                          file_location(path));
      return out;
    }

    /// Closes `out`; an OptionError when something written did not reach the file.
    inline void close_output(std::ofstream &out, const std::string &path,
                             const std::string &what = "output file")
    {
      out.close();
      if (!out)
        throw OptionError("writing the " + what + " failed (disk full?)", file_location(path));
    }

    /// Writes `text` to `out` and closes it (see close_output).
    inline void write_and_close(std::ofstream &out, const std::string &text, const std::string &path)
    {
      out.write(text.data(), static_cast<std::streamsize>(text.size()));
      close_output(out, path);
    }

    /// Appends v in shortest round-trip form (std::to_chars), so it reads back
    /// bit-identical.
    inline void append_number(std::string &s, double v)
    {
      char       buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, v);
      s.append(buf, static_cast<std::size_t>(r.ptr - buf));
    }
    inline void append_number(std::string &s, long long v)
    {
      char       buf[24];
      const auto r = std::to_chars(buf, buf + sizeof buf, v);
      s.append(buf, static_cast<std::size_t>(r.ptr - buf));
    }

    /// An output file written in order, its long runs of lines formatted on threads:
    /// lines(n, format) makes the text of items 0 .. n − 1 in chunks of chunk_items
    /// (format(text, lo, hi) appends items [lo, hi) in order), up to two chunks per
    /// thread at a time, and writes each round of chunks as it completes, so the
    /// memory held is a few chunks and the bytes are the same for every thread count.
    /// Small pieces go through operator<< into a buffer written in large blocks.
    /// (Formatting numbers, not the disk, is what takes the time of a large mesh file.)
    class ParallelText
    {
    public:
      static constexpr std::size_t chunk_items = 1 << 14;

      ParallelText(const std::string &path, unsigned threads)
          : out_(open_output(path))
          , path_(path)
          , threads_(detail::thread_count(threads))
      {
        buffer_.reserve(1 << 20);
      }
      ~ParallelText() { flush(); }

      ParallelText &operator<<(const std::string &s) { return append(s.data(), s.size()); }
      ParallelText &operator<<(const char *s) { return append(s, std::char_traits<char>::length(s)); }
      ParallelText &operator<<(char c) { return append(&c, 1); }
      ParallelText &operator<<(double v)
      {
        char       buf[32];
        const auto r = std::to_chars(buf, buf + sizeof buf, v);
        return append(buf, static_cast<std::size_t>(r.ptr - buf));
      }
      template <class Int, class = std::enable_if_t<std::is_integral_v<Int>>> ParallelText &operator<<(Int v)
      {
        char       buf[24];
        const auto r = std::to_chars(buf, buf + sizeof buf, v);
        return append(buf, static_cast<std::size_t>(r.ptr - buf));
      }

      template <class Format> void lines(std::size_t n, const Format &format)
      {
        flush();
        const std::size_t        n_chunks = (n + chunk_items - 1) / chunk_items;
        std::vector<std::string> text(std::min<std::size_t>(n_chunks, 2 * std::size_t(threads_)));
        for (std::size_t first = 0; first < n_chunks; first += text.size())
          {
            const std::size_t k = std::min(text.size(), n_chunks - first);
            detail::parallel_for(k, threads_, [&](std::size_t j) {
              const std::size_t lo = (first + j) * chunk_items;
              text[j].clear();
              format(text[j], lo, std::min(n, lo + chunk_items));
            });
            for (std::size_t j = 0; j < k; ++j)
              out_.write(text[j].data(), static_cast<std::streamsize>(text[j].size()));
          }
      }
      /// lines() with one call format(text, i) per item.
      template <class Format> void each(std::size_t n, const Format &format)
      {
        lines(n, [&format](std::string &text, std::size_t lo, std::size_t hi) {
          for (std::size_t i = lo; i < hi; ++i)
            format(text, i);
        });
      }
      unsigned threads() const { return threads_; }

      void finish()
      {
        flush();
        close_output(out_, path_);
      }

    private:
      ParallelText &append(const char *s, std::size_t n)
      {
        buffer_.append(s, n);
        if (buffer_.size() > (1u << 20))
          flush();
        return *this;
      }
      void flush()
      {
        out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
        buffer_.clear();
      }

      std::ofstream out_;
      std::string   path_;
      unsigned      threads_;
      std::string   buffer_;
    };

    /// The region of triangle t, or of quad q; 0 where the mesh has no regions.
    inline int region_of_triangle(const Mesh &mesh, std::size_t t)
    {
      return t < mesh.triangle_region.size() ? mesh.triangle_region[t] : 0;
    }
    inline int region_of_quad(const Mesh &mesh, std::size_t q)
    {
      return q < mesh.quad_region.size() ? mesh.quad_region[q] : 0;
    }

    /// The region of every cell: the triangles' and then the quads'.
    inline std::vector<int> cell_regions(const Mesh &mesh)
    {
      std::vector<int> regions;
      for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
        regions.push_back(region_of_triangle(mesh, t));
      for (std::size_t q = 0; q < mesh.n_quads(); ++q)
        regions.push_back(region_of_quad(mesh, q));
      return regions;
    }

    /// Triangle t, or quad q, has midside nodes (order 2).
    inline bool quadratic_triangle(const Mesh &mesh, std::size_t t)
    {
      return t < mesh.element_order.size() && mesh.element_order[t] == 2;
    }
    inline bool quadratic_quad(const Mesh &mesh, std::size_t q)
    {
      return q < mesh.quad_order.size() && mesh.quad_order[q] == 2;
    }

    /// Every element edge as (min, max), of the triangles and then the quads, sorted;
    /// an edge of two elements appears twice.
    inline std::vector<std::pair<VertexId, VertexId>> sorted_element_edges(const Mesh &mesh)
    {
      std::vector<std::pair<VertexId, VertexId>> e;
      e.reserve(mesh.triangles.size() + mesh.quads.size());
      for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
        {
          const VertexId a = mesh.triangles[i], b = mesh.triangles[next_triangle_slot(i)];
          e.emplace_back(std::min(a, b), std::max(a, b));
        }
      for (std::size_t i = 0; i < mesh.quads.size(); ++i)
        {
          const VertexId a = mesh.quads[i], b = mesh.quads[next_quad_slot(i)];
          e.emplace_back(std::min(a, b), std::max(a, b));
        }
      std::sort(e.begin(), e.end());
      return e;
    }

    /// The distinct values of `ids`, in increasing order.
    inline std::vector<int> sorted_distinct(std::vector<int> ids)
    {
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      return ids;
    }
  } // namespace io_detail
} // namespace afd
