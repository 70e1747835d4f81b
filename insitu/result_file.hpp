#pragma once
// Result files: analysis.h5 (one group per task) and text files, each written atomically
// (write NAME.tmp, close, rename). The data model is plain: a group holds named datasets of
// int64 or double values with their dimensions, and scalar attributes. HDF5 stays inside
// result_file.cpp.
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace pyrobed::insitu {

struct Dataset {
    std::string name;
    std::vector<std::uint64_t> dims; // row-major; the product is the number of values
    std::variant<std::vector<std::int64_t>, std::vector<double>> data;
    std::string unit; // stored as the attribute "unit" when not empty
};

struct Attribute {
    std::string name;
    std::variant<std::int64_t, double, std::string> value;
};

struct ResultGroup {
    std::string name;
    std::vector<Attribute> attributes;
    std::vector<Dataset> datasets;

    const Dataset* find(const std::string& dataset) const;
};

struct ResultFile {
    std::vector<Attribute> attributes; // on the root group
    std::vector<ResultGroup> groups;

    const ResultGroup* find(const std::string& group) const;
};

/// Writes `path` atomically (path + ".tmp", then rename). Throws std::runtime_error on failure.
void write_result_file(const std::string& path, const ResultFile& file);
/// Reads a file written by write_result_file (datasets of int64 or double, attributes).
ResultFile read_result_file(const std::string& path);
/// Writes text atomically.
void write_text_file(const std::string& path, const std::string& text);

/// Bitwise equality (NaN equals NaN with the same bits); on a difference, `why` says where.
bool same_bits(const ResultFile& a, const ResultFile& b, std::string* why = nullptr);

} // namespace pyrobed::insitu
