#include "insitu/result_file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace pyrobed::insitu {

namespace {

[[noreturn]] void h5_fail(const std::string& what, const std::string& path) {
    throw std::runtime_error("HDF5: cannot " + what + " in " + path);
}

// RAII for HDF5 identifiers.
class Hid {
public:
    Hid(hid_t id, herr_t (*close)(hid_t), const std::string& what, const std::string& path)
        : m_id(id)
        , m_close(close) {
        if (id < 0) h5_fail(what, path);
    }
    ~Hid() {
        if (m_id >= 0) m_close(m_id);
    }
    Hid(const Hid&) = delete;
    Hid& operator=(const Hid&) = delete;
    operator hid_t() const { return m_id; }

private:
    hid_t m_id;
    herr_t (*m_close)(hid_t);
};

void write_attribute(hid_t obj, const Attribute& a, const std::string& path) {
    Hid space(H5Screate(H5S_SCALAR), H5Sclose, "create a dataspace", path);
    if (const auto* i = std::get_if<std::int64_t>(&a.value)) {
        Hid at(H5Acreate2(obj, a.name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT),
               H5Aclose, "create attribute " + a.name, path);
        if (H5Awrite(at, H5T_NATIVE_INT64, i) < 0) h5_fail("write attribute " + a.name, path);
    } else if (const auto* d = std::get_if<double>(&a.value)) {
        Hid at(H5Acreate2(obj, a.name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT),
               H5Aclose, "create attribute " + a.name, path);
        if (H5Awrite(at, H5T_NATIVE_DOUBLE, d) < 0) h5_fail("write attribute " + a.name, path);
    } else {
        const auto& s = std::get<std::string>(a.value);
        Hid type(H5Tcopy(H5T_C_S1), H5Tclose, "copy a string type", path);
        H5Tset_size(type, std::max<std::size_t>(1, s.size()));
        Hid at(H5Acreate2(obj, a.name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
               "create attribute " + a.name, path);
        std::string padded = s.empty() ? std::string(1, '\0') : s;
        if (H5Awrite(at, type, padded.data()) < 0) h5_fail("write attribute " + a.name, path);
    }
}

void write_dataset(hid_t group, const Dataset& d, const std::string& path) {
    std::vector<hsize_t> dims(d.dims.begin(), d.dims.end());
    Hid space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
              "create the dataspace of " + d.name, path);
    const bool is_int = std::holds_alternative<std::vector<std::int64_t>>(d.data);
    Hid set(H5Dcreate2(group, d.name.c_str(), is_int ? H5T_STD_I64LE : H5T_IEEE_F64LE, space,
                       H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            H5Dclose, "create dataset " + d.name, path);
    herr_t rc = 0;
    if (is_int) {
        const auto& v = std::get<std::vector<std::int64_t>>(d.data);
        if (!v.empty())
            rc = H5Dwrite(set, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    } else {
        const auto& v = std::get<std::vector<double>>(d.data);
        if (!v.empty())
            rc = H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    }
    if (rc < 0) h5_fail("write dataset " + d.name, path);
    if (!d.unit.empty()) write_attribute(set, {"unit", d.unit}, path);
}

Attribute read_attribute(hid_t obj, const char* name, const std::string& path) {
    Hid at(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose, std::string("open attribute ") + name, path);
    Hid type(H5Aget_type(at), H5Tclose, "get an attribute type", path);
    Attribute a;
    a.name = name;
    switch (H5Tget_class(type)) {
    case H5T_INTEGER: {
        std::int64_t v = 0;
        if (H5Aread(at, H5T_NATIVE_INT64, &v) < 0) h5_fail("read attribute", path);
        a.value = v;
        break;
    }
    case H5T_FLOAT: {
        double v = 0;
        if (H5Aread(at, H5T_NATIVE_DOUBLE, &v) < 0) h5_fail("read attribute", path);
        a.value = v;
        break;
    }
    case H5T_STRING: {
        std::string s(H5Tget_size(type), '\0');
        if (H5Aread(at, type, s.data()) < 0) h5_fail("read attribute", path);
        s.resize(std::strlen(s.c_str()));
        a.value = s;
        break;
    }
    default:
        h5_fail(std::string("read attribute ") + name + " of an unsupported type", path);
    }
    return a;
}

std::vector<Attribute> read_attributes(hid_t obj, const std::string& path) {
    H5O_info_t info;
    if (H5Oget_info2(obj, &info, H5O_INFO_NUM_ATTRS) < 0) h5_fail("get object info", path);
    std::vector<Attribute> out;
    for (hsize_t i = 0; i < info.num_attrs; ++i) {
        char name[256];
        if (H5Aget_name_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof(name),
                               H5P_DEFAULT) < 0)
            h5_fail("get an attribute name", path);
        out.push_back(read_attribute(obj, name, path));
    }
    return out;
}

std::vector<std::string> link_names(hid_t group, const std::string& path) {
    H5G_info_t info;
    if (H5Gget_info(group, &info) < 0) h5_fail("get group info", path);
    std::vector<std::string> names;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        const ssize_t n =
            H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
        if (n < 0) h5_fail("get a link name", path);
        std::string s(static_cast<std::size_t>(n) + 1, '\0');
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, s.data(), s.size(),
                           H5P_DEFAULT);
        s.resize(static_cast<std::size_t>(n));
        names.push_back(s);
    }
    return names;
}

Dataset read_dataset(hid_t group, const std::string& name, const std::string& path) {
    Hid set(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset " + name, path);
    Hid space(H5Dget_space(set), H5Sclose, "get a dataspace", path);
    Hid type(H5Dget_type(set), H5Tclose, "get a type", path);
    Dataset d;
    d.name = name;
    const int rank = H5Sget_simple_extent_ndims(space);
    std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    std::size_t n = 1;
    for (hsize_t x : dims) {
        d.dims.push_back(x);
        n *= static_cast<std::size_t>(x);
    }
    herr_t rc = 0;
    if (H5Tget_class(type) == H5T_INTEGER) {
        std::vector<std::int64_t> v(n);
        if (n > 0) rc = H5Dread(set, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
        d.data = std::move(v);
    } else {
        std::vector<double> v(n);
        if (n > 0) rc = H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
        d.data = std::move(v);
    }
    if (rc < 0) h5_fail("read dataset " + name, path);
    if (H5Aexists(set, "unit") > 0)
        d.unit = std::get<std::string>(read_attribute(set, "unit", path).value);
    return d;
}

bool same_value(const Attribute& a, const Attribute& b) {
    if (a.value.index() != b.value.index()) return false;
    if (const auto* d = std::get_if<double>(&a.value))
        return std::memcmp(d, &std::get<double>(b.value), sizeof(double)) == 0;
    return a.value == b.value;
}

bool same_attributes(const std::vector<Attribute>& a, const std::vector<Attribute>& b,
                     const std::string& where, std::string* why) {
    if (a.size() != b.size()) {
        if (why) *why = where + ": different numbers of attributes";
        return false;
    }
    for (const Attribute& x : a) {
        const auto y =
            std::find_if(b.begin(), b.end(), [&](const Attribute& c) { return c.name == x.name; });
        if (y == b.end() || !same_value(x, *y)) {
            if (why) *why = where + ": attribute " + x.name + " differs";
            return false;
        }
    }
    return true;
}

} // namespace

const Dataset* ResultGroup::find(const std::string& dataset) const {
    for (const auto& d : datasets)
        if (d.name == dataset) return &d;
    return nullptr;
}

const ResultGroup* ResultFile::find(const std::string& group) const {
    for (const auto& g : groups)
        if (g.name == group) return &g;
    return nullptr;
}

void write_result_file(const std::string& path, const ResultFile& file) {
    const std::string tmp = path + ".tmp";
    {
        Hid f(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
              "create the file", tmp);
        for (const auto& a : file.attributes) write_attribute(f, a, tmp);
        for (const auto& g : file.groups) {
            Hid grp(H5Gcreate2(f, g.name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                    "create group " + g.name, tmp);
            for (const auto& a : g.attributes) write_attribute(grp, a, tmp);
            for (const auto& d : g.datasets) write_dataset(grp, d, tmp);
        }
        if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) h5_fail("flush", tmp);
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

ResultFile read_result_file(const std::string& path) {
    Hid f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "open the file", path);
    ResultFile out;
    out.attributes = read_attributes(f, path);
    for (const std::string& gname : link_names(f, path)) {
        Hid grp(H5Gopen2(f, gname.c_str(), H5P_DEFAULT), H5Gclose, "open group " + gname, path);
        ResultGroup g;
        g.name = gname;
        g.attributes = read_attributes(grp, path);
        for (const std::string& dname : link_names(grp, path))
            g.datasets.push_back(read_dataset(grp, dname, path));
        out.groups.push_back(std::move(g));
    }
    return out;
}

void write_text_file(const std::string& path, const std::string& text) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
        os << text;
        os.flush();
        if (!os) throw std::runtime_error("cannot write " + tmp);
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

bool same_bits(const ResultFile& a, const ResultFile& b, std::string* why) {
    if (!same_attributes(a.attributes, b.attributes, "/", why)) return false;
    if (a.groups.size() != b.groups.size()) {
        if (why) *why = "different numbers of groups";
        return false;
    }
    for (std::size_t g = 0; g < a.groups.size(); ++g) {
        const ResultGroup& ga = a.groups[g];
        const ResultGroup* gb = b.find(ga.name);
        if (gb == nullptr) {
            if (why) *why = "group " + ga.name + " missing";
            return false;
        }
        if (!same_attributes(ga.attributes, gb->attributes, ga.name, why)) return false;
        if (ga.datasets.size() != gb->datasets.size()) {
            if (why) *why = ga.name + ": different numbers of datasets";
            return false;
        }
        for (const Dataset& da : ga.datasets) {
            const Dataset* db = gb->find(da.name);
            const std::string where = ga.name + "/" + da.name;
            if (db == nullptr || db->dims != da.dims || db->data.index() != da.data.index()) {
                if (why) *why = where + ": missing, or different shape or type";
                return false;
            }
            const bool same = std::visit(
                [&](const auto& va) {
                    const auto& vb = std::get<std::decay_t<decltype(va)>>(db->data);
                    return va.size() == vb.size() &&
                           (va.empty() ||
                            std::memcmp(va.data(), vb.data(), va.size() * sizeof(va[0])) == 0);
                },
                da.data);
            if (!same) {
                if (why) *why = where + ": values differ";
                return false;
            }
        }
    }
    return true;
}

} // namespace pyrobed::insitu
