# libFuzzer targets (PITWALL_FUZZ, clang only; built and run by scripts/test-hardened.sh).
# fuzz_requests: what the service does with a request before any solver runs (docs/service.md
# "Fuzzing"). Its seed corpus is made from openapi.yaml's request examples and data/ by
# seed_corpus.py when it runs, never committed.
add_executable(fuzz_requests ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_requests.cpp)
target_compile_options(fuzz_requests PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_requests PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_requests PRIVATE pitwall_server pitwall_api pitwall_warnings)
