#pragma once
// The pyrobed case-file schema (TOML) and the functions that turn a case file into a Case.
// The schema is declared in case_schema.cpp with base/config.hpp; docs/case-reference.md is
// generated from it (`pyrobed schema > docs/case-reference.md`).
#include "base/config.hpp"
#include "simulation/case.hpp"

#include <string>
#include <vector>

namespace pyrobed::simulation {

/// The schema of a case file (built once).
const config::Schema& case_schema();

/// Parse and validate a case; overrides are "key=value" strings (`--set`), applied before
/// validation. source_name names the text in messages and is the base of relative paths.
/// Throws InputError ("file:line:col: message", one problem per line).
Case parse_case(const std::string& toml_text, const std::string& source_name,
                const std::vector<std::string>& overrides);

/// Reads the file and calls parse_case(); an unreadable file is an InputError naming it.
Case read_case(const std::string& path, const std::vector<std::string>& overrides);

/// The generated docs/case-reference.md text.
std::string case_reference_markdown();

} // namespace pyrobed::simulation
