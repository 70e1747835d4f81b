# Char-sand collision harness (bench/char_contact/main.cpp, docs/light-particles.md); built only
# on request: cmake --build build --target bench_char_contact
add_executable(bench_char_contact EXCLUDE_FROM_ALL main.cpp)
target_link_libraries(bench_char_contact PRIVATE pyrobed::contact pyrobed_warnings)
