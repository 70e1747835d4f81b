#include "base/config.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <tuple>
#include <utility>

namespace pyrobed::config {

namespace {

constexpr std::string_view set_prefix = "--set ";

std::string lower(std::string_view s) {
    std::string r(s);
    for (char& c : r)
        if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    return r;
}

std::string trim(std::string_view s) {
    std::size_t b = 0, e = s.size();
    while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
    while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
    return std::string(s.substr(b, e - b));
}

std::string last_component(std::string_view dotted) {
    auto p = dotted.rfind('.');
    return std::string(p == std::string_view::npos ? dotted : dotted.substr(p + 1));
}

std::string join(const std::vector<std::string>& v, std::string_view sep, std::string_view quote) {
    std::string r;
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (i) r += sep;
        r += quote;
        r += v[i];
        r += quote;
    }
    return r;
}

} // namespace

std::string format_float(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[64];
    auto res = std::to_chars(buf, buf + sizeof buf, v);
    std::string s(buf, res.ptr);
    // TOML floats need a '.', an exponent, inf or nan; keep 1.0 recognisable as a float.
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
}

namespace {

std::string quote_string(std::string_view s) {
    std::string r = "\"";
    for (char c : s) {
        switch (c) {
        case '"':
            r += "\\\"";
            break;
        case '\\':
            r += "\\\\";
            break;
        case '\n':
            r += "\\n";
            break;
        case '\t':
            r += "\\t";
            break;
        case '\r':
            r += "\\r";
            break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
                r += buf;
            } else {
                r += c;
            }
        }
    }
    return r + "\"";
}

double parse_bound(std::string_view text) {
    std::string s = trim(text);
    if (s == "inf" || s == "+inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    auto caret = s.find('^');
    if (caret != std::string::npos)
        return std::pow(parse_bound(s.substr(0, caret)), parse_bound(s.substr(caret + 1)));
    char* end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size())
        throw InternalError("schema: bad range bound '" + s + "'");
    return v;
}

/// A value for "must be X, not <describe>": tables are not spelled out.
std::string describe(const toml::node& n) {
    if (n.is_table()) return "a table";
    if (n.is_array_of_tables()) return "an array of tables";
    return format_value(n);
}

bool is_number(const toml::node& n) {
    return n.is_floating_point() || n.is_integer();
}

double number(const toml::node& n) {
    if (auto i = n.value_exact<std::int64_t>()) return static_cast<double>(*i);
    return *n.value_exact<double>();
}

bool has_set_origin(const toml::node& n) {
    const auto& p = n.source().path;
    return p && std::string_view(*p).substr(0, set_prefix.size()) == set_prefix;
}

bool has_position(const toml::node& n) {
    return has_set_origin(n) || n.source().begin.line > 0;
}

toml::node_type element_type(Type t) {
    switch (t) {
    case Type::float2:
    case Type::float3:
        return toml::node_type::floating_point;
    case Type::int3:
        return toml::node_type::integer;
    case Type::bool3:
        return toml::node_type::boolean;
    default:
        return toml::node_type::string;
    }
}

std::size_t element_count(Type t) {
    return t == Type::string2 || t == Type::float2 ? 2 : 3;
}

bool is_numeric_type(Type t) {
    return t == Type::floating || t == Type::integer || t == Type::float2 || t == Type::float3 ||
           t == Type::int3;
}

std::string type_description(const Key& k) {
    switch (k.type) {
    case Type::floating:
        return "a float";
    case Type::integer:
        return "an integer";
    case Type::boolean:
        return "true or false";
    case Type::string:
        return "a string";
    case Type::enumeration:
        return "one of " + join(k.enum_values, ", ", "'");
    case Type::float2:
        return "an array of 2 floats";
    case Type::float3:
        return "an array of 3 floats";
    case Type::int3:
        return "an array of 3 integers";
    case Type::bool3:
        return "an array of 3 bools";
    case Type::string2:
        return "an array of 2 strings";
    case Type::string_list:
        return "an array of strings";
    }
    return "?";
}

std::string plain_type(Type t) {
    switch (t) {
    case Type::floating:
        return "float";
    case Type::integer:
        return "integer";
    case Type::boolean:
        return "bool";
    case Type::string:
        return "string";
    case Type::enumeration:
        return "enum";
    case Type::float2:
        return "array of 2 floats";
    case Type::float3:
        return "array of 3 floats";
    case Type::int3:
        return "array of 3 integers";
    case Type::bool3:
        return "array of 3 bools";
    case Type::string2:
        return "array of 2 strings";
    case Type::string_list:
        return "array of strings";
    }
    return "?";
}

/// "(kg/m^3, allowed (0, inf))", "(array of 3 floats, m)", "(string)".
std::string key_summary(const Key& k) {
    std::vector<std::string> parts;
    if (k.type == Type::floating || k.type == Type::integer) {
        parts.push_back(k.unit);
    } else if (k.type == Type::enumeration) {
        parts.push_back("one of " + join(k.enum_values, ", ", "'"));
    } else {
        parts.push_back(plain_type(k.type));
        if (k.unit != "-") parts.push_back(k.unit);
    }
    if (k.range) parts.push_back("allowed " + k.range->text);
    // Appends rather than "(" + join(...): the latter trips GCC 12's false -Wrestrict.
    std::string r = "(";
    r += join(parts, ", ", "");
    r += ')';
    return r;
}

std::string unit_suffix(const Key& k) {
    return is_numeric_type(k.type) ? " (" + k.unit + ")" : std::string();
}

std::string cell(std::string s);

std::string default_cell(const Key& k) {
    if (!k.required_condition.empty()) return "required when " + cell(k.required_condition);
    if (!k.default_toml) return "required";
    std::string r = "`";
    r += cell(*k.default_toml);
    r += '`';
    return r;
}

std::string cell(std::string s) {
    std::string r;
    for (char c : s) {
        if (c == '|')
            r += "\\|";
        else
            r += c;
    }
    return r;
}

} // namespace

// ---------------------------------------------------------------------------------------------

std::string type_name(Type t) {
    switch (t) {
    case Type::floating:
        return "float";
    case Type::integer:
        return "integer";
    case Type::boolean:
        return "bool";
    case Type::string:
        return "string";
    case Type::enumeration:
        return "enum";
    case Type::float2:
        return "float2";
    case Type::float3:
        return "float3";
    case Type::int3:
        return "int3";
    case Type::bool3:
        return "bool3";
    case Type::string2:
        return "string2";
    case Type::string_list:
        return "string_list";
    }
    return "?";
}

Range Range::parse(std::string_view text) {
    Range r;
    r.text = trim(text);
    const std::string& s = r.text;
    auto comma = s.find(',');
    if (s.size() < 5 || (s.front() != '(' && s.front() != '[') ||
        (s.back() != ')' && s.back() != ']') || comma == std::string::npos)
        throw InternalError("schema: bad range '" + s + "'");
    r.min_open = s.front() == '(';
    r.max_open = s.back() == ')';
    r.min = parse_bound(std::string_view(s).substr(1, comma - 1));
    r.max = parse_bound(std::string_view(s).substr(comma + 1, s.size() - comma - 2));
    return r;
}

bool Range::contains(double v) const {
    if (std::isnan(v)) return false;
    bool lo_ok = min_open ? v > min : v >= min;
    bool hi_ok = max_open ? v < max : v <= max;
    return lo_ok && hi_ok;
}

bool Range::contains(std::int64_t v) const {
    // long double holds every int64 and 2^63 exactly, so [0, 2^63) works as written.
    long double x = static_cast<long double>(v);
    long double lo = min, hi = max;
    bool lo_ok = min_open ? x > lo : x >= lo;
    bool hi_ok = max_open ? x < hi : x <= hi;
    return lo_ok && hi_ok;
}

// ---------------------------------------------------------------------------------------------

namespace {
Key make_key(std::string name, Type type, std::string unit, std::string_view range,
             std::string doc) {
    Key k;
    k.name = std::move(name);
    k.type = type;
    k.unit = std::move(unit);
    if (!range.empty()) k.range = Range::parse(range);
    k.doc = std::move(doc);
    return k;
}
} // namespace

Key Key::floating(std::string name, std::string unit, std::string_view range, std::string doc) {
    return make_key(std::move(name), Type::floating, std::move(unit), range, std::move(doc));
}
Key Key::integer(std::string name, std::string_view range, std::string doc) {
    return make_key(std::move(name), Type::integer, "-", range, std::move(doc));
}
Key Key::boolean(std::string name, std::string doc) {
    return make_key(std::move(name), Type::boolean, "-", "", std::move(doc));
}
Key Key::string(std::string name, std::string doc) {
    return make_key(std::move(name), Type::string, "-", "", std::move(doc));
}
Key Key::enumeration(std::string name, std::vector<std::string> values, std::string doc) {
    Key k = make_key(std::move(name), Type::enumeration, "-", "", std::move(doc));
    k.enum_values = std::move(values);
    return k;
}
Key Key::float2(std::string name, std::string unit, std::string doc) {
    return make_key(std::move(name), Type::float2, std::move(unit), "", std::move(doc));
}
Key Key::float3(std::string name, std::string unit, std::string doc) {
    return make_key(std::move(name), Type::float3, std::move(unit), "", std::move(doc));
}
Key Key::int3(std::string name, std::string_view range, std::string doc) {
    return make_key(std::move(name), Type::int3, "-", range, std::move(doc));
}
Key Key::bool3(std::string name, std::string doc) {
    return make_key(std::move(name), Type::bool3, "-", "", std::move(doc));
}
Key Key::string2(std::string name, std::string doc) {
    return make_key(std::move(name), Type::string2, "-", "", std::move(doc));
}
Key Key::string_list(std::string name, std::string doc) {
    return make_key(std::move(name), Type::string_list, "-", "", std::move(doc));
}

Key&& Key::with_default(std::string toml_literal) && {
    default_toml = std::move(toml_literal);
    return std::move(*this);
}

Key&& Key::when(std::string key, std::vector<std::string> values) && {
    only_when = Condition{std::move(key), std::move(values)};
    return std::move(*this);
}

Key&& Key::with_check(Check c) && {
    check = std::move(c);
    return std::move(*this);
}

Key&& Key::required_when(std::string condition) && {
    required_condition = std::move(condition);
    return std::move(*this);
}

Key&& Key::with_range(std::string_view interval) && {
    range = Range::parse(interval);
    return std::move(*this);
}

Section& Section::add(Key k) {
    if (find(k.name)) throw InternalError("schema: duplicate key '" + name + "." + k.name + "'");
    if (k.only_when) {
        const Key* ctrl = find(k.only_when->key);
        if (!ctrl || ctrl->type != Type::enumeration)
            throw InternalError("schema: '" + name + "." + k.name +
                                "' depends on an undeclared enumeration '" + k.only_when->key +
                                "'");
    }
    keys.push_back(std::move(k));
    return *this;
}

const Key* Section::find(std::string_view key) const {
    for (const Key& k : keys)
        if (k.name == key) return &k;
    return nullptr;
}

std::string Section::header() const {
    return kind == SectionKind::table ? "[" + name + "]" : "[[" + name + "]]";
}

Section& Schema::add_section(std::string name, std::string doc, SectionKind kind,
                             Presence presence) {
    if (find(name)) throw InternalError("schema: duplicate section '" + name + "'");
    auto dot = name.rfind('.');
    if (dot != std::string::npos) {
        const Section* parent = find(std::string_view(name).substr(0, dot));
        if (!parent || parent->kind != SectionKind::table)
            throw InternalError("schema: section '" + name + "' needs a parent table section");
    }
    Section s;
    s.name = std::move(name);
    s.doc = std::move(doc);
    s.kind = kind;
    s.presence = presence;
    sections_.push_back(std::move(s));
    return sections_.back();
}

const Section* Schema::find(std::string_view name) const {
    for (const Section& s : sections_)
        if (s.name == name) return &s;
    return nullptr;
}

std::vector<const Section*> Schema::children(std::string_view parent) const {
    std::vector<const Section*> r;
    for (const Section& s : sections_) {
        auto dot = s.name.rfind('.');
        std::string_view p =
            dot == std::string::npos ? std::string_view() : std::string_view(s.name).substr(0, dot);
        if (p == parent) r.push_back(&s);
    }
    return r;
}

// ---------------------------------------------------------------------------------------------

std::size_t edit_distance(std::string_view a_in, std::string_view b_in) {
    const std::string a = lower(a_in), b = lower(b_in);
    const std::size_t n = a.size(), m = b.size();
    std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
    for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
    for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
    for (std::size_t i = 1; i <= n; ++i) {
        for (std::size_t j = 1; j <= m; ++j) {
            std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    }
    return d[n][m];
}

std::string nearest(std::string_view word, const std::vector<std::string>& candidates) {
    std::string best;
    std::size_t best_d = std::numeric_limits<std::size_t>::max();
    const std::string w = lower(word);
    for (const std::string& c : candidates) {
        std::size_t d = edit_distance(word, c);
        // "density" for "density_kg_m3": a name given without its unit suffix.
        if (w.size() >= 3 && lower(c).rfind(w + "_", 0) == 0) d = std::min<std::size_t>(d, 1);
        const std::size_t longest = std::max(word.size(), c.size());
        const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
        if (d <= limit && d < longest && d < best_d) {
            best_d = d;
            best = c;
        }
    }
    return best;
}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
    std::string n = nearest(word, candidates);
    return n.empty() ? std::string() : "; did you mean '" + n + "'?";
}

std::string format_value(const toml::node& n) {
    if (auto s = n.as_string()) return quote_string(s->get());
    if (auto i = n.as_integer()) return std::to_string(i->get());
    if (auto f = n.as_floating_point()) return format_float(f->get());
    if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
    if (auto a = n.as_array()) {
        std::string r = "[";
        for (std::size_t i = 0; i < a->size(); ++i) {
            if (i) r += ", ";
            r += format_value(*a->get(i));
        }
        return r + "]";
    }
    if (auto t = n.as_table()) {
        std::string r = "{";
        bool first = true;
        for (auto&& [k, v] : *t) {
            r += first ? " " : ", ";
            first = false;
            r += std::string(k.str()) + " = " + format_value(v);
        }
        return r + (first ? "}" : " }");
    }
    std::ostringstream os;
    n.visit([&](auto&& x) { os << x; });
    return os.str();
}

// ---------------------------------------------------------------------------------------------

void ErrorList::add(std::string where, std::string message, std::uint32_t line,
                    std::uint32_t column) {
    errors_.push_back({line, column, errors_.size(), std::move(where) + ": " + std::move(message)});
}

void ErrorList::throw_if_any() const {
    if (errors_.empty()) return;
    std::vector<Entry> sorted = errors_;
    std::sort(sorted.begin(), sorted.end(), [](const Entry& a, const Entry& b) {
        return std::tie(a.line, a.column, a.order) < std::tie(b.line, b.column, b.order);
    });
    std::string msg;
    for (std::size_t i = 0; i < sorted.size(); ++i) {
        if (i) msg += '\n';
        msg += sorted[i].text;
    }
    throw InputError(msg);
}

// ---------------------------------------------------------------------------------------------

Document Document::parse(std::string_view text, const std::string& source_name) {
    Document doc;
    doc.source_name_ = source_name;
    try {
        doc.table_ = toml::parse(text, std::string_view(source_name));
    } catch (const toml::parse_error& e) {
        std::ostringstream os;
        os << source_name << ':' << e.source().begin.line << ':' << e.source().begin.column
           << ": TOML syntax error: " << e.description();
        throw InputError(os.str());
    }
    return doc;
}

std::string Document::where(const toml::node& n, const toml::node* fallback) const {
    if (has_set_origin(n)) return *n.source().path;
    const auto& b = n.source().begin;
    if (b.line > 0)
        return source_name_ + ":" + std::to_string(b.line) + ":" + std::to_string(b.column);
    if (fallback) return where(*fallback);
    return source_name_;
}

void Document::add_error(ErrorList& errors, const toml::node& n, const std::string& message,
                         const toml::node* fallback) const {
    const toml::node* at = &n;
    if (!has_position(n) && fallback) at = fallback;
    std::uint32_t line = 0, column = 0;
    if (!has_set_origin(*at)) {
        line = at->source().begin.line;
        column = at->source().begin.column;
    }
    errors.add(where(*at), message, line, column);
}

std::string Document::to_toml() const {
    std::ostringstream os;
    os << toml::toml_formatter(table_);
    return os.str();
}

// --set -----------------------------------------------------------------------------------------

namespace {

struct PathComponent {
    std::string name;
    std::optional<std::size_t> index;
};

} // namespace

void Document::apply_override(const Schema& schema, std::string_view assignment) {
    const std::string origin = std::string(set_prefix) + std::string(assignment);
    auto fail = [&](const std::string& msg) { throw InputError(origin + ": " + msg); };

    auto eq = assignment.find('=');
    if (eq == std::string_view::npos) fail("expected key=value, e.g. time.steps=100");
    const std::string key_path = trim(assignment.substr(0, eq));
    const std::string value_text = trim(assignment.substr(eq + 1));
    if (key_path.empty()) fail("expected key=value, e.g. time.steps=100");

    // Split "contact.pairs[0].friction" into components.
    std::vector<PathComponent> comps;
    std::size_t start = 0;
    while (start <= key_path.size()) {
        auto dot = key_path.find('.', start);
        std::string part =
            key_path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        PathComponent c;
        auto br = part.find('[');
        if (br != std::string::npos) {
            if (part.back() != ']') fail("malformed key '" + key_path + "'");
            const std::string idx = part.substr(br + 1, part.size() - br - 2);
            std::size_t value = 0;
            auto res = std::from_chars(idx.data(), idx.data() + idx.size(), value);
            if (idx.empty() || res.ec != std::errc() || res.ptr != idx.data() + idx.size())
                fail("malformed index in '" + key_path + "'");
            c.index = value;
            part = part.substr(0, br);
        }
        if (part.empty()) fail("malformed key '" + key_path + "'");
        c.name = part;
        comps.push_back(std::move(c));
        if (dot == std::string::npos) break;
        start = dot + 1;
    }

    toml::table* cur = &table_;
    const Section* sec = nullptr; // nullptr: top level
    std::string shown;            // the path so far, with indices as given
    for (std::size_t ci = 0; ci < comps.size(); ++ci) {
        const PathComponent& c = comps[ci];
        const bool last = ci + 1 == comps.size();
        const std::string prefix = shown.empty() ? std::string() : shown + ".";
        const std::string here = prefix + c.name;
        std::vector<std::string> candidates;
        if (sec)
            for (const Key& k : sec->keys) candidates.push_back(k.name);
        const std::vector<const Section*> subs = schema.children(sec ? sec->name : "");
        const Section* sub = nullptr;
        for (const Section* s : subs) {
            candidates.push_back(last_component(s->name));
            if (last_component(s->name) == c.name) sub = s;
        }
        const Key* key = sec ? sec->find(c.name) : nullptr;

        if (last) {
            if (!key) {
                std::string hint = nearest(c.name, candidates);
                if (sub)
                    fail("'" + here + "' is a section " + sub->header() + "; set one of its keys");
                fail("unknown key '" + key_path + "'" +
                     (hint.empty() ? std::string() : "; did you mean '" + prefix + hint + "'?"));
            }
            if (c.index)
                fail("'" + here + "' is a value; give the whole value, e.g. " + here + "=[...]");
            break;
        }
        if (!sub) {
            std::string hint = nearest(c.name, candidates);
            if (key) fail("'" + here + "' is a key, not a section");
            fail("unknown key '" + key_path + "'" +
                 (hint.empty() ? std::string() : "; did you mean '" + prefix + hint + "'?"));
        }
        if (sub->kind == SectionKind::table) {
            if (c.index) fail("'" + here + "' is a table " + sub->header() + ", not an array");
            toml::node* n = cur->get(c.name);
            if (!n) {
                cur->insert(c.name, toml::table{});
                n = cur->get(c.name);
            }
            if (!n->is_table()) fail("'" + here + "' in the case file is not a table");
            cur = n->as_table();
            shown = here;
        } else {
            if (!c.index)
                fail("'" + here + "' is an array of tables " + sub->header() + "; use " + here +
                     "[N]." + "key (N from 0)");
            toml::node* n = cur->get(c.name);
            toml::array* arr = n ? n->as_array() : nullptr;
            const std::size_t count = arr ? arr->size() : 0;
            if (*c.index >= count)
                fail(here + "[" + std::to_string(*c.index) + "] does not exist; the case has " +
                     std::to_string(count) + " " + sub->header() + " entr" +
                     (count == 1 ? "y" : "ies"));
            toml::node* elem = arr->get(*c.index);
            if (!elem->is_table())
                fail("'" + here + "' in the case file is not an array of tables");
            cur = elem->as_table();
            shown = here + "[" + std::to_string(*c.index) + "]";
        }
        sec = sub;
    }

    // Parse the value as TOML; an unparsable value (a bare word) is a string.
    toml::table parsed;
    try {
        parsed = toml::parse("v = " + value_text, std::string_view(origin));
    } catch (const toml::parse_error&) {
        parsed = toml::parse("v = " + quote_string(value_text), std::string_view(origin));
    }
    if (parsed.size() != 1 || !parsed.get("v"))
        parsed = toml::parse("v = " + quote_string(value_text), std::string_view(origin));
    cur->insert_or_assign(comps.back().name, std::move(*parsed.get("v")));
}

// validation ------------------------------------------------------------------------------------

namespace {

class Validator {
public:
    Validator(const Schema& schema, const Document& doc, ErrorList& errors)
        : schema_(schema)
        , doc_(doc)
        , errors_(errors) {}

    /// Checks the entries of t against section sec (nullptr = top level) and recurses.
    void table(const Section* sec, const std::string& path, toml::table& t,
               const toml::node* anchor) {
        if (has_position(t)) anchor = &t;
        const std::string sname = sec ? sec->name : "";
        const std::vector<const Section*> subs = schema_.children(sname);
        auto find_sub = [&](std::string_view n) -> const Section* {
            for (const Section* s : subs)
                if (last_component(s->name) == n) return s;
            return nullptr;
        };
        std::vector<std::string> suggested; // names offered by did-you-mean
        auto child_path = [&](std::string_view n) {
            return path.empty() ? std::string(n) : path + "." + std::string(n);
        };

        for (auto&& [k, v] : t) {
            const std::string kname(k.str());
            if (const Section* sub = find_sub(kname)) {
                section(*sub, child_path(kname), v, anchor);
                continue;
            }
            if (sec && sec->find(kname)) continue;
            std::vector<std::string> candidates;
            if (sec)
                for (const Key& key : sec->keys) candidates.push_back(key.name);
            for (const Section* s : subs) candidates.push_back(last_component(s->name));
            std::string msg;
            if (sec) {
                msg = "unknown key '" + kname + "' in " + sec->header();
            } else if (v.is_table() || v.is_array_of_tables()) {
                msg = "unknown section '" + kname + "'";
            } else {
                msg = "unknown key '" + kname + "' at the top level; keys belong in a section";
                for (const Section& s : schema_.sections())
                    if (s.find(kname)) {
                        msg += "; did you mean '" + s.name + "." + kname + "'?";
                        candidates.clear();
                        break;
                    }
            }
            const std::string hint = nearest(kname, candidates);
            if (!hint.empty()) {
                msg += "; did you mean '" + hint + "'?";
                suggested.push_back(hint); // not also reported as missing
            }
            const bool is_table = v.is_table() || v.is_array_of_tables();
            std::uint32_t line = is_table ? v.source().begin.line : k.source().begin.line;
            std::uint32_t col = is_table ? v.source().begin.column : k.source().begin.column;
            if (has_set_origin(v)) {
                errors_.add(doc_.where(v), msg);
            } else {
                errors_.add(doc_.source_name() + ":" + std::to_string(line) + ":" +
                                std::to_string(col),
                            msg, line, col);
            }
        }

        if (sec)
            for (const Key& key : sec->keys)
                check_key(*sec, key, path, t, anchor,
                          std::find(suggested.begin(), suggested.end(), key.name) !=
                              suggested.end());

        for (const Section* sub : subs) {
            const std::string n = last_component(sub->name);
            if (t.contains(n)) continue;
            if (std::find(suggested.begin(), suggested.end(), n) != suggested.end()) continue;
            if (sub->presence == Presence::required) {
                std::string msg = "missing required section " + sub->header();
                if (sub->kind == SectionKind::array)
                    msg += " (at least " + std::to_string(sub->min_count) + ")";
                error(anchor ? *anchor : t, msg + ": " + sub->doc);
            } else if (sub->kind == SectionKind::table) {
                t.insert(n, toml::table{});
                section(*sub, child_path(n), *t.get(n), anchor);
            }
        }
    }

private:
    void error(const toml::node& at, const std::string& msg, const toml::node* fallback = nullptr) {
        doc_.add_error(errors_, at, msg, fallback);
    }

    void section(const Section& sec, const std::string& path, toml::node& v,
                 const toml::node* anchor) {
        if (sec.kind == SectionKind::table) {
            if (!v.is_table()) {
                error(v, "'" + path + "' must be a table " + sec.header() + ", not " + describe(v),
                      anchor);
                return;
            }
            table(&sec, path, *v.as_table(), anchor);
            return;
        }
        toml::array* arr = v.as_array();
        if (!arr || (!arr->empty() && !arr->is_array_of_tables())) {
            error(v,
                  "'" + path + "' must be an array of tables " + sec.header() + ", not " +
                      describe(v),
                  anchor);
            return;
        }
        if (arr->size() < sec.min_count) {
            error(v,
                  "'" + path + "' has " + std::to_string(arr->size()) + " entries; at least " +
                      std::to_string(sec.min_count) + " required",
                  anchor);
        }
        const toml::node* arr_anchor = has_position(v) ? &v : anchor;
        for (std::size_t i = 0; i < arr->size(); ++i)
            table(&sec, path + "[" + std::to_string(i) + "]", *arr->get(i)->as_table(), arr_anchor);
    }

    void check_key(const Section& sec, const Key& key, const std::string& path, toml::table& t,
                   const toml::node* anchor, bool misspelled) {
        const std::string full = path + "." + key.name;
        toml::node* v = t.get(key.name);
        bool applicable = true;
        std::string control_value;
        if (key.only_when) {
            const Key* ctrl = sec.find(key.only_when->key);
            const toml::node* cv = t.get(key.only_when->key);
            if (cv) {
                auto s = cv->value_exact<std::string>();
                if (!s) return; // wrong type; reported with the controlling key
                control_value = *s;
            } else if (ctrl->default_toml) {
                control_value =
                    *toml::parse("v = " + *ctrl->default_toml)["v"].value<std::string>();
            } else {
                return; // the controlling key is missing; reported
            }
            const auto& allowed = ctrl->enum_values;
            if (std::find(allowed.begin(), allowed.end(), control_value) == allowed.end()) return;
            const auto& vals = key.only_when->values;
            applicable = std::find(vals.begin(), vals.end(), control_value) != vals.end();
        }
        const std::string condition =
            key.only_when ? key.only_when->key + " = '" + control_value + "'" : std::string();

        if (v) {
            if (!applicable) {
                std::string only;
                for (std::size_t i = 0; i < key.only_when->values.size(); ++i)
                    only += (i ? " or '" : "'") + key.only_when->values[i] + "'";
                const toml::key& k = t.find(key.name)->first;
                std::string msg = "key '" + full + "' does not apply to " + condition +
                                  " (only to " + key.only_when->key + " = " + only + ")";
                if (has_set_origin(*v)) {
                    error(*v, msg);
                } else {
                    const auto& b = k.source().begin;
                    errors_.add(doc_.source_name() + ":" + std::to_string(b.line) + ":" +
                                    std::to_string(b.column),
                                msg, b.line, b.column);
                }
                return;
            }
            value(key, full, *v, anchor);
            return;
        }
        if (!applicable || misspelled || !key.required_condition.empty()) return;
        if (key.default_toml) {
            toml::table d = toml::parse("v = " + *key.default_toml);
            t.insert(key.name, *d.get("v")); // a copy: no source position
            return;
        }
        std::string msg = "missing required key '" + full + "' " + key_summary(key);
        if (key.only_when) msg += " for " + condition;
        error(anchor ? *anchor : t, msg + ": " + key.doc, &t);
    }

    void value(const Key& key, const std::string& full, toml::node& v, const toml::node* anchor) {
        const std::string shown = full + " = " + format_value(v) + unit_suffix(key);
        auto wrong_type = [&] {
            error(v, shown + " has the wrong type; expected " + type_description(key), anchor);
        };
        auto out_of_range = [&](const std::string& what, const toml::node& n) {
            error(n,
                  what + " = " + format_value(n) + unit_suffix(key) + " is out of range; allowed " +
                      key.range->text,
                  anchor);
        };
        switch (key.type) {
        case Type::floating:
            if (!is_number(v)) return wrong_type();
            if (key.range && !key.range->contains(number(v))) return out_of_range(full, v);
            if (!key.range && !std::isfinite(number(v)))
                return error(v, shown + " must be a finite number", anchor);
            break;
        case Type::integer:
            if (!v.is_integer()) return wrong_type();
            if (key.range && !key.range->contains(*v.value_exact<std::int64_t>()))
                return out_of_range(full, v);
            break;
        case Type::boolean:
            if (!v.is_boolean()) return wrong_type();
            break;
        case Type::string:
            if (!v.is_string()) return wrong_type();
            break;
        case Type::enumeration: {
            auto s = v.value_exact<std::string>();
            if (!s) return wrong_type();
            const auto& vals = key.enum_values;
            if (std::find(vals.begin(), vals.end(), *s) == vals.end()) {
                error(v,
                      shown + " is not allowed; expected " + type_description(key) +
                          did_you_mean(*s, vals),
                      anchor);
                return;
            }
            break;
        }
        case Type::float2:
        case Type::float3:
        case Type::int3:
        case Type::bool3:
        case Type::string2: {
            toml::array* a = v.as_array();
            if (!a || a->size() != element_count(key.type)) return wrong_type();
            const toml::node_type et = element_type(key.type);
            for (std::size_t i = 0; i < a->size(); ++i) {
                const toml::node& e = *a->get(i);
                const bool ok =
                    et == toml::node_type::floating_point ? is_number(e) : e.type() == et;
                if (!ok) return wrong_type();
            }
            if ((key.type == Type::float2 || key.type == Type::float3) && !key.range) {
                for (std::size_t i = 0; i < a->size(); ++i)
                    if (!std::isfinite(number(*a->get(i))))
                        return error(v, shown + " must be finite", anchor);
            }
            if (key.range) {
                for (std::size_t i = 0; i < a->size(); ++i) {
                    const toml::node& e = *a->get(i);
                    const bool in = key.type == Type::int3
                                        ? key.range->contains(*e.value_exact<std::int64_t>())
                                        : key.range->contains(number(e));
                    if (!in) return out_of_range(full + "[" + std::to_string(i) + "]", e);
                }
            }
            break;
        }
        case Type::string_list: {
            const toml::array* a = v.as_array();
            if (!a) return wrong_type();
            for (const toml::node& e : *a)
                if (!e.is_string()) return wrong_type();
            break;
        }
        }
        if (key.check) {
            std::string reason = key.check(v);
            if (!reason.empty()) error(v, shown + " is invalid: " + reason, anchor);
        }
    }

    const Schema& schema_;
    const Document& doc_;
    ErrorList& errors_;
};

} // namespace

void Document::validate(const Schema& schema) {
    ErrorList errors;
    Validator(schema, *this, errors).table(nullptr, "", table_, &table_);
    errors.throw_if_any();
}

// markdown --------------------------------------------------------------------------------------

std::string markdown_reference(const Schema& schema, std::string_view title,
                               std::string_view intro) {
    std::ostringstream os;
    os << "# " << title << "\n\n" << intro << "\n";
    for (const Section& s : schema.sections()) {
        os << "\n## `" << s.header() << "`\n\n" << s.doc;
        if (s.kind == SectionKind::array)
            os << " Array of tables; at least " << s.min_count << " "
               << (s.min_count == 1 ? "entry" : "entries")
               << (s.presence == Presence::required ? "." : " when present.");
        if (s.presence == Presence::optional) os << " Optional section.";
        os << "\n";
        if (s.keys.empty()) continue;
        os << "\n| key | type | unit | allowed | default | description |\n"
           << "|---|---|---|---|---|---|\n";
        for (const Key& k : s.keys) {
            std::string allowed;
            if (k.type == Type::enumeration)
                allowed = join(k.enum_values, ", ", "`");
            else if (k.range)
                allowed = k.range->text;
            std::string doc = k.doc;
            if (k.only_when) {
                doc += ". Only for `" + k.only_when->key +
                       "` = " + join(k.only_when->values, " or ", "`") + ".";
            }
            os << "| `" << k.name << "` | " << type_name(k.type) << " | " << cell(k.unit) << " | "
               << cell(allowed) << " | " << default_cell(k) << " | " << cell(doc) << " |\n";
        }
    }
    return os.str();
}

// typed access ----------------------------------------------------------------------------------

namespace {

const toml::node& need(const toml::table& t, std::string_view key) {
    const toml::node* n = t.get(key);
    if (!n) throw InternalError("config: validated value '" + std::string(key) + "' is absent");
    return *n;
}

[[noreturn]] void mistyped(std::string_view key) {
    throw InternalError("config: validated value '" + std::string(key) + "' has the wrong type");
}

template <typename T, std::size_t N, typename F>
std::array<T, N> get_array(const toml::table& t, std::string_view key, F element) {
    const toml::array* a = need(t, key).as_array();
    if (!a || a->size() != N) mistyped(key);
    std::array<T, N> r{};
    for (std::size_t i = 0; i < N; ++i) r[i] = element(*a->get(i));
    return r;
}

} // namespace

double get_float(const toml::table& t, std::string_view key) {
    const toml::node& n = need(t, key);
    if (!is_number(n)) mistyped(key);
    return number(n);
}

std::int64_t get_int(const toml::table& t, std::string_view key) {
    auto v = need(t, key).value_exact<std::int64_t>();
    if (!v) mistyped(key);
    return *v;
}

bool get_bool(const toml::table& t, std::string_view key) {
    auto v = need(t, key).value_exact<bool>();
    if (!v) mistyped(key);
    return *v;
}

std::string get_string(const toml::table& t, std::string_view key) {
    auto v = need(t, key).value_exact<std::string>();
    if (!v) mistyped(key);
    return *v;
}

std::array<double, 2> get_float2(const toml::table& t, std::string_view key) {
    return get_array<double, 2>(t, key, [&](const toml::node& e) {
        if (!is_number(e)) mistyped(key);
        return number(e);
    });
}

std::array<double, 3> get_float3(const toml::table& t, std::string_view key) {
    return get_array<double, 3>(t, key, [&](const toml::node& e) {
        if (!is_number(e)) mistyped(key);
        return number(e);
    });
}

std::array<std::int64_t, 3> get_int3(const toml::table& t, std::string_view key) {
    return get_array<std::int64_t, 3>(t, key, [&](const toml::node& e) {
        auto v = e.value_exact<std::int64_t>();
        if (!v) mistyped(key);
        return *v;
    });
}

std::array<bool, 3> get_bool3(const toml::table& t, std::string_view key) {
    return get_array<bool, 3>(t, key, [&](const toml::node& e) {
        auto v = e.value_exact<bool>();
        if (!v) mistyped(key);
        return *v;
    });
}

std::array<std::string, 2> get_string2(const toml::table& t, std::string_view key) {
    return get_array<std::string, 2>(t, key, [&](const toml::node& e) {
        auto v = e.value_exact<std::string>();
        if (!v) mistyped(key);
        return *v;
    });
}

std::vector<std::string> get_string_list(const toml::table& t, std::string_view key) {
    const toml::array* a = need(t, key).as_array();
    if (!a) mistyped(key);
    std::vector<std::string> r;
    for (const toml::node& e : *a) {
        auto v = e.value_exact<std::string>();
        if (!v) mistyped(key);
        r.push_back(*v);
    }
    return r;
}

std::vector<const toml::table*> get_tables(const toml::table& t, std::string_view key) {
    std::vector<const toml::table*> r;
    const toml::node* n = t.get(key);
    if (!n) return r;
    const toml::array* a = n->as_array();
    if (!a) mistyped(key);
    for (const toml::node& e : *a) {
        if (!e.is_table()) mistyped(key);
        r.push_back(e.as_table());
    }
    return r;
}

} // namespace pyrobed::config
