#pragma once
// Generic, schema-driven configuration files (TOML). A Schema declares sections (tables or arrays
// of tables) and their keys with type, unit, allowed range, default and a one-line doc. A Document
// is parsed TOML text plus `--set key=value` overrides; validate() checks it against the schema,
// fills in the defaults and reports every problem as "file:line:column: message" through
// InputError. Nothing here knows about DEM: the pyrobed schema is in simulation/case_schema.cpp.
//
// Adding a section:
//     Section& s = schema.add_section("gas", "Gas phase", SectionKind::table, Presence::optional);
//     s.add(Key::floating("viscosity_pa_s", "Pa s", "(0, inf)", "dynamic viscosity"));
//     s.add(Key::floating("pressure_pa", "Pa", "(0, inf)", "mean pressure").with_default("1e5"));
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

namespace pyrobed::config {

enum class Type {
    floating,
    integer,
    boolean,
    string,
    enumeration,
    float2,
    float3,
    int3,
    bool3,
    string2,
    string_list // an array of any length of strings
};

/// "float", "integer", "array of 3 floats", ...
std::string type_name(Type t);

/// An interval of allowed values, written like "(0, inf)", "[0, 1]", "[1, 1e9]" or "[0, 2^63)".
/// Applies to numbers and to each component of float2/float3/int3.
struct Range {
    double min = 0.0, max = 0.0;
    bool min_open = true, max_open = true;
    std::string text; // as written in the schema; shown in messages and docs

    /// Parses the interval notation; throws InternalError on a malformed range (a schema bug).
    static Range parse(std::string_view text);
    bool contains(double v) const;
    bool contains(std::int64_t v) const;
};

/// A key applies only when a sibling enumeration key has one of the listed values, e.g.
/// spacing_m applies only when kind = "lattice". Outside that condition the key is forbidden;
/// inside it, it is required unless it has a default.
struct Condition {
    std::string key;
    std::vector<std::string> values;
};

/// Extra validation of a value that already has the right type: returns "" when fine, otherwise
/// the reason, e.g. "'wall' is reserved for the domain walls".
using Check = std::function<std::string(const toml::node&)>;

struct Key {
    std::string name;
    Type type = Type::floating;
    std::string unit = "-";
    std::optional<Range> range;
    std::optional<std::string>
        default_toml; // TOML literal ("20.0", "[0, 0, 0]", "\"zero\""); none = required
    std::string doc;
    std::vector<std::string> enum_values; // Type::enumeration
    std::optional<Condition> only_when;
    Check check;

    // Factories; the unit is "-" for dimensionless values.
    static Key floating(std::string name, std::string unit, std::string_view range,
                        std::string doc);
    static Key integer(std::string name, std::string_view range, std::string doc);
    static Key boolean(std::string name, std::string doc);
    static Key string(std::string name, std::string doc);
    static Key enumeration(std::string name, std::vector<std::string> values, std::string doc);
    static Key float2(std::string name, std::string unit, std::string doc);
    static Key float3(std::string name, std::string unit, std::string doc);
    static Key int3(std::string name, std::string_view range, std::string doc);
    static Key bool3(std::string name, std::string doc);
    static Key string2(std::string name, std::string doc);
    /// An array of strings of any length (e.g. analysis.tasks); the elements are checked by a
    /// with_check() of the caller, which knows what they name.
    static Key string_list(std::string name, std::string doc);

    Key&& with_default(std::string toml_literal) &&;
    Key&& when(std::string key, std::vector<std::string> values) &&;
    Key&& with_check(Check c) &&;
    Key&& with_range(std::string_view interval) &&; // e.g. for float3 components
    /// The key may be absent as far as its section goes: it is required by a condition in
    /// another section, which the case reader checks (e.g. a material's heat capacity "when
    /// heat.model = \"particles\""); `condition` is shown in the docs.
    Key&& required_when(std::string condition) &&;
    std::string required_condition; // required_when(); empty: the usual rules
};

enum class SectionKind { table, array };    // [name] or [[name]]
enum class Presence { required, optional }; // whether the section must appear

struct Section {
    std::string name; // dotted path: "domain", "contact.pairs"
    std::string doc;
    SectionKind kind = SectionKind::table;
    Presence presence = Presence::required;
    std::size_t min_count = 1; // arrays: fewest entries when present
    std::vector<Key> keys;

    Section& add(Key k);
    const Key* find(std::string_view key) const;
    /// "[domain]" or "[[contact.pairs]]"
    std::string header() const;
};

class Schema {
public:
    /// Sections are kept in declaration order (used for docs). A dotted name needs its parent
    /// section declared first.
    Section& add_section(std::string name, std::string doc, SectionKind kind = SectionKind::table,
                         Presence presence = Presence::required);
    const Section* find(std::string_view name) const;
    const std::deque<Section>& sections() const { return sections_; }
    /// Direct child sections of `parent` ("" = top level), in declaration order.
    std::vector<const Section*> children(std::string_view parent) const;

private:
    std::deque<Section> sections_; // a deque: add_section() keeps earlier references valid
};

/// Optimal-string-alignment (Damerau-Levenshtein) distance, case-insensitive.
std::size_t edit_distance(std::string_view a, std::string_view b);
/// The candidate nearest to `word`, if close enough to be a plausible typo, else "".
std::string nearest(std::string_view word, const std::vector<std::string>& candidates);
/// "; did you mean 'X'?" or "".
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

/// Shortest round-trip text of a float, TOML style: 0.1, 2.0, 1e-05, inf.
std::string format_float(double v);
/// A value as it would be written in TOML, compactly: 1.5, "sand", [true, false, false].
std::string format_value(const toml::node& n);

/// Errors with positions; sorted by position when thrown, one per line.
class ErrorList {
public:
    void add(std::string where, std::string message, std::uint32_t line = 0,
             std::uint32_t column = 0);
    bool empty() const { return errors_.empty(); }
    std::size_t size() const { return errors_.size(); }
    /// Throws InputError with all errors sorted by (line, column, insertion order).
    void throw_if_any() const;

private:
    struct Entry {
        std::uint32_t line, column;
        std::size_t order;
        std::string text;
    };
    std::vector<Entry> errors_;
};

/// A parsed TOML document with its source name.
class Document {
public:
    /// Parses TOML text; syntax errors throw InputError "source:line:col: TOML syntax error: ...".
    static Document parse(std::string_view text, const std::string& source_name);

    /// Applies "key.path[i].key=value". The key path must exist in the schema (did-you-mean
    /// otherwise, located at "--set key=value"); missing tables are created, array indices must
    /// exist. The value is TOML (1, 2.5, true, [1, 2, 3], "text"); an unparsable value is taken
    /// as a string, so name=sand works.
    void apply_override(const Schema& schema, std::string_view assignment);

    /// Validates against the schema and fills in defaults (also creates absent optional table
    /// sections). Throws InputError listing every problem.
    void validate(const Schema& schema);

    /// "file:line:col" of a node; "--set key=value" for override values. For nodes without a
    /// position (defaults) the fallback's location, or the source name.
    std::string where(const toml::node& n, const toml::node* fallback = nullptr) const;
    /// Adds an error located at node n (or the fallback when n has no position).
    void add_error(ErrorList& errors, const toml::node& n, const std::string& message,
                   const toml::node* fallback = nullptr) const;

    /// The document as TOML text.
    std::string to_toml() const;

    toml::table& table() { return table_; }
    const toml::table& table() const { return table_; }
    const std::string& source_name() const { return source_name_; }

private:
    toml::table table_;
    std::string source_name_;
};

/// Markdown reference of a schema: per section a heading, its doc and a table of the keys.
std::string markdown_reference(const Schema& schema, std::string_view title,
                               std::string_view intro);

// Typed access to validated values (throw InternalError if the value is absent or mistyped).
double get_float(const toml::table& t, std::string_view key);
std::int64_t get_int(const toml::table& t, std::string_view key);
bool get_bool(const toml::table& t, std::string_view key);
std::string get_string(const toml::table& t, std::string_view key);
std::array<double, 2> get_float2(const toml::table& t, std::string_view key);
std::array<double, 3> get_float3(const toml::table& t, std::string_view key);
std::array<std::int64_t, 3> get_int3(const toml::table& t, std::string_view key);
std::array<bool, 3> get_bool3(const toml::table& t, std::string_view key);
std::array<std::string, 2> get_string2(const toml::table& t, std::string_view key);
std::vector<std::string> get_string_list(const toml::table& t, std::string_view key);
/// The array of tables t[key]; empty if absent.
std::vector<const toml::table*> get_tables(const toml::table& t, std::string_view key);

} // namespace pyrobed::config
