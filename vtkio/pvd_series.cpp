#include "vtkio/pvd_series.hpp"

#include "base/error.hpp"
#include "vtkio/files.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace pyrobed::vtkio {
namespace {

std::string xml_unescape(const std::string& s) {
    static const std::pair<const char*, char> entities[] = {
        {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
    std::string out;
    for (std::size_t i = 0; i < s.size();) {
        bool replaced = false;
        if (s[i] == '&')
            for (const auto& [ent, c] : entities) {
                const std::string_view e(ent);
                if (s.compare(i, e.size(), e) == 0) {
                    out += c;
                    i += e.size();
                    replaced = true;
                    break;
                }
            }
        if (!replaced) out += s[i++];
    }
    return out;
}

int line_of(const std::string& text, std::size_t pos) {
    return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

// Attributes of the tag whose body is text[begin, end): name="value" or name='value'.
std::map<std::string, std::string> attributes(const std::string& text, std::size_t begin,
                                              std::size_t end, const std::string& name) {
    std::map<std::string, std::string> out;
    std::size_t i = begin;
    const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
    while (i < end) {
        while (i < end && (space(text[i]) || text[i] == '/')) ++i;
        if (i >= end) break;
        const std::size_t key_begin = i;
        while (i < end && text[i] != '=' && !space(text[i])) ++i;
        const std::string key = text.substr(key_begin, i - key_begin);
        while (i < end && space(text[i])) ++i;
        if (i >= end || text[i] != '=')
            throw InputError(name + ":" + std::to_string(line_of(text, i)) + ": attribute '" + key +
                             "' without a value");
        ++i;
        while (i < end && space(text[i])) ++i;
        if (i >= end || (text[i] != '"' && text[i] != '\''))
            throw InputError(name + ":" + std::to_string(line_of(text, i)) + ": attribute '" + key +
                             "' value is not quoted");
        const char quote = text[i++];
        const std::size_t value_end = text.find(quote, i);
        if (value_end == std::string::npos || value_end > end)
            throw InputError(name + ":" + std::to_string(line_of(text, i)) + ": attribute '" + key +
                             "' value is not terminated");
        out[key] = xml_unescape(text.substr(i, value_end - i));
        i = value_end + 1;
    }
    return out;
}

std::string format_time(double t) {
    char buf[64];
    // Shortest text that reads back to the same double: times survive a rewrite exactly.
    const auto r = std::to_chars(buf, buf + sizeof buf, t);
    return std::string(buf, r.ptr);
}

} // namespace

std::vector<PvdEntry> parse_pvd(const std::string& text, const std::string& name) {
    const std::size_t root = text.find("<VTKFile");
    if (root == std::string::npos)
        throw InputError(name + ": not a ParaView .pvd file (no <VTKFile> element)");
    const std::size_t root_end = text.find('>', root);
    if (root_end == std::string::npos)
        throw InputError(name + ":" + std::to_string(line_of(text, root)) +
                         ": unterminated <VTKFile> tag");
    const auto root_attr = attributes(text, root + 8, root_end, name);
    if (const auto it = root_attr.find("type"); it == root_attr.end() || it->second != "Collection")
        throw InputError(name + ":" + std::to_string(line_of(text, root)) +
                         ": <VTKFile> is not of type \"Collection\"");

    std::vector<PvdEntry> out;
    for (std::size_t pos = text.find("<DataSet", root_end); pos != std::string::npos;
         pos = text.find("<DataSet", pos + 1)) {
        const int line = line_of(text, pos);
        const std::string where = name + ":" + std::to_string(line);
        const std::size_t end = text.find('>', pos);
        if (end == std::string::npos) throw InputError(where + ": unterminated <DataSet> tag");
        const auto attr = attributes(text, pos + 8, end, name);
        PvdEntry e;
        const auto file = attr.find("file");
        if (file == attr.end() || file->second.empty())
            throw InputError(where + ": <DataSet> without a file attribute");
        e.file = file->second;
        if (const auto ts = attr.find("timestep"); ts != attr.end()) {
            const std::string& v = ts->second;
            const auto r = std::from_chars(v.data(), v.data() + v.size(), e.time);
            if (r.ec != std::errc() || r.ptr != v.data() + v.size())
                throw InputError(where + ": timestep \"" + v + "\" is not a number");
        }
        if (const auto part = attr.find("part"); part != attr.end() && !part->second.empty()) {
            const std::string& v = part->second;
            const auto r = std::from_chars(v.data(), v.data() + v.size(), e.part);
            if (r.ec != std::errc() || r.ptr != v.data() + v.size())
                throw InputError(where + ": part \"" + v + "\" is not an integer");
        }
        out.push_back(std::move(e));
    }
    return out;
}

std::string format_pvd(const std::vector<PvdEntry>& entries) {
    std::ostringstream os;
    os << "<?xml version=\"1.0\"?>\n"
          "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
          "  <Collection>\n";
    for (const PvdEntry& e : entries)
        os << "    <DataSet timestep=\"" << format_time(e.time) << "\" group=\"\" part=\"" << e.part
           << "\" file=\"" << detail::xml_escape(e.file) << "\"/>\n";
    os << "  </Collection>\n"
          "</VTKFile>\n";
    return os.str();
}

PvdSeries::PvdSeries(std::string path)
    : m_path(std::move(path)) {
    std::ifstream in(m_path, std::ios::binary);
    if (!in) {
        if (std::filesystem::exists(m_path))
            throw InputError("cannot read the ParaView series " + m_path);
        return;
    }
    std::ostringstream text;
    text << in.rdbuf();
    m_entries = parse_pvd(text.str(), m_path);
}

void PvdSeries::add(double time, std::string relative_file, int part) {
    if (relative_file.empty())
        throw InputError("ParaView series " + m_path + ": empty file name at time " +
                         format_time(time));
    if (!m_entries.empty() && time < m_entries.back().time)
        throw InputError("ParaView series " + m_path + ": time " + format_time(time) +
                         " is before the last entry's " + format_time(m_entries.back().time) +
                         " (truncate_after() first when resuming)");
    const auto same = std::find_if(m_entries.begin(), m_entries.end(), [&](const PvdEntry& e) {
        return e.time == time && e.part == part;
    });
    if (same != m_entries.end())
        same->file = std::move(relative_file);
    else
        m_entries.push_back({time, part, std::move(relative_file)});
    save();
}

std::size_t PvdSeries::truncate_after(double time) {
    const std::size_t before = m_entries.size();
    std::erase_if(m_entries, [&](const PvdEntry& e) { return e.time > time; });
    save();
    return before - m_entries.size();
}

void PvdSeries::save() const {
    detail::write_text_atomic(m_path, format_pvd(m_entries));
}

} // namespace pyrobed::vtkio
