// The generic schema mechanism (base/config.hpp) on a small made-up schema.
#include "base/config.hpp"
#include "base/error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

using namespace pyrobed;
using config::Key;

namespace {

config::Schema toy_schema() {
    config::Schema s;
    auto& box = s.add_section("box", "A box.");
    box.add(Key::floating("size_m", "m", "(0, inf)", "edge length"));
    box.add(Key::floating("fill", "-", "[0, 1]", "fill fraction").with_default("0.5"));
    box.add(Key::integer("count", "[1, 100]", "number of things").with_default("3"));
    box.add(Key::boolean("closed", "whether the lid is on").with_default("true"));
    box.add(Key::float3("origin_m", "m", "corner").with_default("[0.0, 0.0, 0.0]"));
    box.add(Key::enumeration("shape", {"cube", "sphere"}, "the shape"));
    box.add(Key::floating("radius_m", "m", "(0, inf)", "sphere radius").when("shape", {"sphere"}));
    auto& items = s.add_section("items", "Things in the box.", config::SectionKind::array);
    items.add(Key::string("label", "a label"));
    items.add(Key::int3("cell", "[0, 9]", "grid cell").with_default("[0, 0, 0]"));
    items.add(Key::bool3("flags", "flags").with_default("[false, false, false]"));
    items.add(Key::string2("pair", "two names").with_default("[\"a\", \"b\"]"));
    items.add(Key::string_list("names", "any number of names").with_default("[]"));
    s.add_section("extra", "Optional extras.", config::SectionKind::table,
                  config::Presence::optional)
        .add(Key::integer("level", "[0, 2^63)", "level").with_default("7"));
    return s;
}

std::string validate_error(const std::string& text, const std::vector<std::string>& sets = {}) {
    const config::Schema s = toy_schema();
    try {
        auto doc = config::Document::parse(text, "toy.toml");
        for (const auto& o : sets) doc.apply_override(s, o);
        doc.validate(s);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

const std::string good = "[box]\n"
                         "size_m = 2.0\n"
                         "shape = \"cube\"\n"
                         "\n"
                         "[[items]]\n"
                         "label = \"x\"\n";

} // namespace

TEST_CASE("ranges parse interval notation and check bounds", "[unit]") {
    const auto open = config::Range::parse("(0, inf)");
    CHECK_FALSE(open.contains(0.0));
    CHECK(open.contains(1e-300));
    CHECK_FALSE(open.contains(std::numeric_limits<double>::infinity()));
    CHECK_FALSE(open.contains(std::nan("")));
    const auto closed = config::Range::parse("[0, 1]");
    CHECK(closed.contains(0.0));
    CHECK(closed.contains(1.0));
    CHECK_FALSE(closed.contains(1.0000001));
    const auto half = config::Range::parse("(0, 1]");
    CHECK_FALSE(half.contains(0.0));
    CHECK(half.contains(1.0));
    const auto big = config::Range::parse("[0, 2^63)");
    CHECK(big.contains(std::numeric_limits<std::int64_t>::max()));
    CHECK_FALSE(big.contains(std::int64_t{-1}));
    const auto ints = config::Range::parse("[1, 1e9]");
    CHECK(ints.contains(std::int64_t{1000000000}));
    CHECK_FALSE(ints.contains(std::int64_t{1000000001}));
    CHECK(ints.text == "[1, 1e9]");
    CHECK_THROWS_AS(config::Range::parse("0, 1"), InternalError);
    CHECK_THROWS_AS(config::Range::parse("[a, 1]"), InternalError);
}

TEST_CASE("edit distance and did-you-mean", "[unit]") {
    CHECK(config::edit_distance("kitten", "sitting") == 3);
    CHECK(config::edit_distance("stifness", "stiffness") == 1);
    CHECK(config::edit_distance("frcition", "friction") == 1); // transposition
    CHECK(config::edit_distance("ABC", "abc") == 0);
    const std::vector<std::string> keys = {"stiffness_n_m", "restitution", "friction"};
    CHECK(config::nearest("stifness_n_m", keys) == "stiffness_n_m");
    CHECK(config::nearest("restitusion", keys) == "restitution");
    CHECK(config::nearest("stiffness", keys) == "stiffness_n_m"); // unit suffix forgotten
    CHECK(config::nearest("colour", keys).empty());
    CHECK(config::nearest("xy", {"lo"}).empty());
    CHECK(config::did_you_mean("frictoin", keys) == "; did you mean 'friction'?");
    CHECK(config::did_you_mean("zzz", keys).empty());
}

TEST_CASE("format_value writes compact TOML", "[unit]") {
    auto t = toml::parse("a = 1.5\nb = [true, false]\nc = \"q\\\"\"\nd = 3\ne = 2.0\nf = 1e-5");
    CHECK(config::format_value(*t.get("a")) == "1.5");
    CHECK(config::format_value(*t.get("b")) == "[true, false]");
    CHECK(config::format_value(*t.get("c")) == "\"q\\\"\"");
    CHECK(config::format_value(*t.get("d")) == "3");
    CHECK(config::format_value(*t.get("e")) == "2.0");
    CHECK(config::format_value(*t.get("f")) == "1e-05");
}

TEST_CASE("a valid document gets its defaults", "[unit]") {
    const config::Schema s = toy_schema();
    auto doc = config::Document::parse(good, "toy.toml");
    doc.validate(s);
    const toml::table& box = *doc.table()["box"].as_table();
    CHECK(config::get_float(box, "size_m") == 2.0);
    CHECK(config::get_float(box, "fill") == 0.5);
    CHECK(config::get_int(box, "count") == 3);
    CHECK(config::get_bool(box, "closed"));
    CHECK(config::get_float3(box, "origin_m") == std::array<double, 3>{0, 0, 0});
    CHECK(config::get_string(box, "shape") == "cube");
    CHECK_FALSE(box.contains("radius_m")); // does not apply to cubes
    const auto items = config::get_tables(doc.table(), "items");
    REQUIRE(items.size() == 1);
    CHECK(config::get_int3(*items[0], "cell") == std::array<std::int64_t, 3>{0, 0, 0});
    CHECK(config::get_bool3(*items[0], "flags") == std::array<bool, 3>{false, false, false});
    CHECK(config::get_string2(*items[0], "pair") == std::array<std::string, 2>{"a", "b"});
    CHECK(config::get_string_list(*items[0], "names").empty());
    // the absent optional section is created with its defaults
    CHECK(config::get_int(*doc.table()["extra"].as_table(), "level") == 7);
    CHECK(doc.to_toml().find("level = 7") != std::string::npos);
}

TEST_CASE("validation errors name file:line:col, path, value, unit and range", "[unit]") {
    CHECK(validate_error(good + "[extra]\nlevel = -1\n") ==
          "toy.toml:8:9: extra.level = -1 (-) is out of range; allowed [0, 2^63)");
    CHECK(validate_error("[box]\nsize_m = -2.0\nshape = \"cube\"\n[[items]]\nlabel = \"x\"\n") ==
          "toy.toml:2:10: box.size_m = -2.0 (m) is out of range; allowed (0, inf)");
    CHECK(validate_error("[box]\nsize_m = \"big\"\nshape = \"cube\"\n[[items]]\nlabel = \"x\"\n") ==
          "toy.toml:2:10: box.size_m = \"big\" (m) has the wrong type; expected a float");
    CHECK(validate_error("[box]\nsize_m = 1\nshape = \"cub\"\n[[items]]\nlabel = \"x\"\n") ==
          "toy.toml:3:9: box.shape = \"cub\" is not allowed; expected one of 'cube', 'sphere'; "
          "did you mean 'cube'?");
    CHECK(validate_error("[box]\nsize_m = 1\nshape = \"sphere\"\n[[items]]\nlabel = \"x\"\n") ==
          "toy.toml:1:1: missing required key 'box.radius_m' (m, allowed (0, inf)) for shape = "
          "'sphere': sphere radius");
    CHECK(validate_error(good + "[[items]]\nlabel = \"y\"\ncell = [0, 10, 0]\n") ==
          "toy.toml:9:12: items[1].cell[1] = 10 (-) is out of range; allowed [0, 9]");
    CHECK(validate_error("[box]\nsize_m = 1\nshape = \"cube\"\norigin_m = [0, nan, 0]\n[[items]]\n"
                         "label = \"x\"\n") ==
          "toy.toml:4:12: box.origin_m = [0, nan, 0] (m) must be finite");
    CHECK(validate_error("[box]\nsize_m = inf\nshape = \"cube\"\n[[items]]\nlabel = \"x\"\n") ==
          "toy.toml:2:10: box.size_m = inf (m) is out of range; allowed (0, inf)");
    CHECK(validate_error(good + "[[items]]\nlabel = \"y\"\nflags = [true]\n") ==
          "toy.toml:9:9: items[1].flags = [true] has the wrong type; expected an array of 3 bools");
    CHECK(validate_error(good + "[[items]]\nlabel = \"y\"\npair = [\"a\", 1]\n") ==
          "toy.toml:9:8: items[1].pair = [\"a\", 1] has the wrong type; expected an array of 2 "
          "strings");
    CHECK(validate_error(good + "[[items]]\nlabl = \"y\"\n") ==
          "toy.toml:8:1: unknown key 'labl' in [[items]]; did you mean 'label'?");
    CHECK(validate_error(good + "[[items]]\ntag = \"y\"\n") ==
          "toy.toml:7:1: missing required key 'items[1].label' (string): a label\n"
          "toy.toml:8:1: unknown key 'tag' in [[items]]");
    CHECK(validate_error("[box]\nsize_m = 1\nshape = \"cube\"\n") ==
          "toy.toml:1:1: missing required section [[items]] (at least 1): Things in the box.");
    CHECK(validate_error(good + "[boxx]\n") ==
          "toy.toml:7:1: unknown section 'boxx'; did you mean 'box'?");
    CHECK(validate_error("items = 3\n[box]\nsize_m = 1\nshape = \"cube\"\n") ==
          "toy.toml:1:9: 'items' must be an array of tables [[items]], not 3");
    CHECK(validate_error("items = []\n[box]\nsize_m = 1\nshape = \"cube\"\n") ==
          "toy.toml:1:9: 'items' has 0 entries; at least 1 required");
    CHECK(validate_error("[box]\nsize_m = 1\nshape = \"cube\"\nradius_m = 1\n[[items]]\nlabel = "
                         "\"x\"\n") ==
          "toy.toml:4:1: key 'box.radius_m' does not apply to shape = 'cube' (only to shape = "
          "'sphere')");
    CHECK(validate_error("[box\n") ==
          "toy.toml:1:5: TOML syntax error: Error while parsing table header: expected ']', saw "
          "'\\n'");
}

TEST_CASE("overrides are validated like file values", "[unit]") {
    const config::Schema s = toy_schema();
    auto doc = config::Document::parse(good, "toy.toml");
    doc.apply_override(s, "box.fill=0.25");
    doc.apply_override(s, "box.origin_m=[1, 2, 3]");
    doc.apply_override(s, "items[0].label=plain words");
    doc.apply_override(s, "items[0].pair=[\"p\", \"q\"]");
    doc.apply_override(s, "extra.level = 9");
    doc.apply_override(s, "box.closed=false");
    doc.apply_override(s, "items[0].names=[\"u\", \"v\", \"w\"]");
    doc.validate(s);
    const toml::table& box = *doc.table()["box"].as_table();
    CHECK(config::get_float(box, "fill") == 0.25);
    CHECK(config::get_float3(box, "origin_m") == std::array<double, 3>{1, 2, 3});
    CHECK_FALSE(config::get_bool(box, "closed"));
    const auto items = config::get_tables(doc.table(), "items");
    CHECK(config::get_string(*items[0], "label") == "plain words");
    CHECK(config::get_string2(*items[0], "pair") == std::array<std::string, 2>{"p", "q"});
    CHECK(config::get_string_list(*items[0], "names") == std::vector<std::string>{"u", "v", "w"});
    CHECK(config::get_int(*doc.table()["extra"].as_table(), "level") == 9);

    CHECK(validate_error(good, {"box.fil=0.2"}) ==
          "--set box.fil=0.2: unknown key 'box.fil'; did you mean 'box.fill'?");
    CHECK(validate_error(good, {"items[0].lable=y"}) ==
          "--set items[0].lable=y: unknown key 'items[0].lable'; did you mean 'items[0].label'?");
    CHECK(validate_error(good, {"bx.size_m=1"}) ==
          "--set bx.size_m=1: unknown key 'bx.size_m'; did you mean 'box'?");
    CHECK(validate_error(good, {"box.fill=2"}) ==
          "--set box.fill=2: box.fill = 2 (-) is out of range; allowed [0, 1]");
    CHECK(validate_error(good, {"box.count=many"}) ==
          "--set box.count=many: box.count = \"many\" (-) has the wrong type; expected an integer");
    CHECK(validate_error(good, {"items[3].label=z"}) ==
          "--set items[3].label=z: items[3] does not exist; the case has 1 [[items]] entry");
    CHECK(validate_error(good, {"items.label=z"}) ==
          "--set items.label=z: 'items' is an array of tables [[items]]; use items[N].key (N "
          "from 0)");
    // a list of strings: any length, every element a string
    CHECK(validate_error(good, {"items[0].names=[\"a\", 3]"}) ==
          "--set items[0].names=[\"a\", 3]: items[0].names = [\"a\", 3] has the wrong type; "
          "expected an array of strings");
    CHECK(validate_error(good, {"items[0].names=\"a\""}) ==
          "--set items[0].names=\"a\": items[0].names = \"a\" has the wrong type; expected an "
          "array of strings");
    CHECK(validate_error(good, {"items[0].names=[]"}).empty());
    CHECK(validate_error(good, {"box"}) == "--set box: expected key=value, e.g. time.steps=100");
    CHECK(validate_error(good, {"box=1"}) ==
          "--set box=1: 'box' is a section [box]; set one of its keys");
    CHECK(validate_error(good, {"box.radius_m=1"}) ==
          "--set box.radius_m=1: key 'box.radius_m' does not apply to shape = 'cube' (only to "
          "shape = 'sphere')");
}

TEST_CASE("markdown reference lists every key", "[unit]") {
    const std::string md = config::markdown_reference(toy_schema(), "Toy", "Intro.");
    CHECK(md.find("# Toy\n\nIntro.\n") == 0);
    CHECK(md.find("## `[box]`") != std::string::npos);
    CHECK(md.find("## `[[items]]`") != std::string::npos);
    CHECK(md.find("| `size_m` | float | m | (0, inf) | required | edge length |") !=
          std::string::npos);
    CHECK(md.find("| `fill` | float | - | [0, 1] | `0.5` | fill fraction |") != std::string::npos);
    CHECK(md.find("| `shape` | enum | - | `cube`, `sphere` | required | the shape |") !=
          std::string::npos);
    CHECK(md.find("sphere radius. Only for `shape` = `sphere`.") != std::string::npos);
}

TEST_CASE("schema declaration mistakes are internal errors", "[unit]") {
    config::Schema s;
    auto& a = s.add_section("a", "A.");
    a.add(Key::boolean("x", "x"));
    CHECK_THROWS_AS(a.add(Key::boolean("x", "again")), InternalError);
    CHECK_THROWS_AS(a.add(Key::boolean("y", "y").when("nope", {"v"})), InternalError);
    CHECK_THROWS_AS(s.add_section("a", "again"), InternalError);
    CHECK_THROWS_AS(s.add_section("b.c", "no parent"), InternalError);
}
