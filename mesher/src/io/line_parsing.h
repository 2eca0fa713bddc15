// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Pieces the line-based readers share (private to mesher/src/io): a file read as
// records of tokens, one record per non-blank line with '#' comments cut off, and
// the parsing of one token as a number.
#pragma once

#include <cstdlib>
#include <istream>
#include <string>
#include <vector>

namespace afd
{
  namespace io_detail
  {
    /// One non-blank line: its number (from 1) and its tokens.
    struct TokenLine
    {
      int                      line = 0;
      std::vector<std::string> tokens;
    };

    /// The tokens of `text` up to its first '#'. Separators are the whitespace
    /// Triangle sees, and commas too when `comma_separates` (CSV exports); any other
    /// byte belongs to a token (and a token that is not a number is reported later).
    inline std::vector<std::string> split_line(std::string text, bool comma_separates)
    {
      const auto hash = text.find('#');
      if (hash != std::string::npos)
        text.resize(hash);
      auto is_sep = [comma_separates](char c) {
        return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f' ||
               (comma_separates && c == ',');
      };
      std::vector<std::string> tokens;
      std::size_t              i = 0;
      while (i < text.size())
        {
          while (i < text.size() && is_sep(text[i]))
            ++i;
          const std::size_t start = i;
          while (i < text.size() && !is_sep(text[i]))
            ++i;
          if (i > start)
            tokens.push_back(text.substr(start, i - start));
        }
      return tokens;
    }

    /// Every non-blank line of `in` (see split_line); `n_lines` is set to the number
    /// of lines read, blank ones included.
    inline std::vector<TokenLine> read_token_lines(std::istream &in, bool comma_separates, int &n_lines)
    {
      std::vector<TokenLine> lines;
      std::string            text;
      n_lines = 0;
      while (std::getline(in, text))
        {
          ++n_lines;
          TokenLine r;
          r.line   = n_lines;
          r.tokens = split_line(text, comma_separates);
          if (!r.tokens.empty())
            lines.push_back(std::move(r));
        }
      return lines;
    }

    /// Parses the whole of `token` as a double (std::strtod); false when it is not a
    /// number or has trailing bytes. Finiteness is the caller's check.
    inline bool parse_number(const std::string &token, double &value)
    {
      char *end = nullptr;
      value     = std::strtod(token.c_str(), &end);
      return end != token.c_str() && *end == '\0';
    }

    /// `token` cut to 40 bytes for a message, with bytes outside printable ASCII as
    /// '?' (it may be a long run of binary bytes); "..." marks a cut when `mark_cut`.
    inline std::string printable_token(const std::string &token, bool mark_cut)
    {
      std::string out;
      for (char c : token.substr(0, 40))
        out += (static_cast<unsigned char>(c) >= 32 && static_cast<unsigned char>(c) < 127) ? c : '?';
      if (mark_cut && token.size() > 40)
        out += "...";
      return out;
    }
  } // namespace io_detail
} // namespace afd
