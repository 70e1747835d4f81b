#pragma once
// Private to vtkio: small file helpers (no VTK).
#include <string>

namespace pyrobed::vtkio::detail {

/// Writes `text` to PATH.tmp, fsyncs it, renames it over PATH (atomic on POSIX file systems) and
/// fsyncs the directory. Throws std::runtime_error naming the path and the system error.
void write_text_atomic(const std::string& path, const std::string& text);

/// Creates the parent directory of `path` if it is missing (safe when several ranks race).
void create_parent_directory(const std::string& path);

/// Renames `from` to `to`, throwing std::runtime_error with both names on failure.
void rename_file(const std::string& from, const std::string& to);

/// "dir/name", or "name" when dir is empty.
std::string join_path(const std::string& dir, const std::string& name);

/// "piece_0007" (InputError for a negative index).
std::string piece_tag(int piece);

/// XML attribute escaping: & < > " '.
std::string xml_escape(const std::string& s);

} // namespace pyrobed::vtkio::detail
