// JSON text to nlohmann::json, with every failure as a message that names
// the place: nlohmann reports a syntax error with its line and column, but a
// number beyond double's range (out_of_range.406, "number overflow parsing
// '1e400'") with neither, and it is not a parse_error, so a reader that
// caught only parse_error let it escape and abort the program (issue 19).
// Header-only; the includer links nlohmann_json.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

namespace stance {

/// "line L, column C" of byte `offset` of `text` (both from 1).
inline std::string TextPosition(const std::string& text, std::size_t offset) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

/// Parses `text` into `out`. False with `error` set ("line 3, column 9: number
/// 1e400 is beyond the range of a double", or nlohmann's own message, which
/// has the position) on any failure; never throws.
inline bool ParseJsonText(const std::string& text, nlohmann::json& out, std::string& error) {
  try {
    out = nlohmann::json::parse(text);
    return true;
  } catch (const nlohmann::json::out_of_range& e) {
    // "... number overflow parsing '1e400'": find that literal in the text.
    const std::string what = e.what();
    const std::size_t open = what.find('\''), close = what.rfind('\'');
    if (open != std::string::npos && close > open + 1) {
      const std::string literal = what.substr(open + 1, close - open - 1);
      const std::size_t at = text.find(literal);
      if (at != std::string::npos) {
        error = TextPosition(text, at) + ": number " + literal + " is beyond the range of a double";
        return false;
      }
    }
    error = what;
  } catch (const nlohmann::json::exception& e) {
    error = e.what();
  }
  return false;
}

}  // namespace stance
