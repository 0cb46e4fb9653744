// JSON form of ContactProblem (input of `stance-solve contact`) and of the
// Phase I / Phase II results. Format: docs/contact-json.md. Not for the tick.
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "stance/contact/phase2.hpp"

namespace stance::contact {

/// A malformed contact-problem file; what() names the file and the field
/// (or the line and column of a JSON syntax error).
class ContactJsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses a problem; `source` names the input in messages. Checks every field
/// and finally Validate().
ContactProblem ContactProblemFromJson(const nlohmann::json& j, const std::string& source);
ContactProblem ReadContactProblemFile(const std::string& path);
nlohmann::json ToJson(const ContactProblem& problem);

nlohmann::json ToJson(const lcp::LcpResult& result);
nlohmann::json ToJson(const Phase1Result& result);
nlohmann::json ToJson(const Phase2Result& result);

}  // namespace stance::contact
