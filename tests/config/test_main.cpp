// Catch2 main for test_config. Runs in the source tree so messages name files as
// tests/config/... whatever the build directory.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <filesystem>

int main(int argc, char* argv[]) {
    std::filesystem::current_path(PYROBED_SOURCE_DIR);
    return Catch::Session().run(argc, argv);
}
