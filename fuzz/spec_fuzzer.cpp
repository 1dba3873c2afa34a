// libFuzzer target for the design-spec parser.
//
// Build (clang from Debian; not part of the default CMake build), seed corpus, run:
//   mkdir -p build-fuzz/corpus && cp tests/bad_specs/*.json paper_repro/*.json build-fuzz/corpus/
//   clang++ -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize=pointer-overflow \
//       -fno-sanitize-recover=undefined \
//       -Isrc -I/usr/include/eigen3 fuzz/spec_fuzzer.cpp src/io/spec.cpp src/lti/*.cpp src/linalg/*.cpp \
//       src/analysis/freqresp.cpp -o build-fuzz/spec_fuzzer
//   build-fuzz/spec_fuzzer -max_total_time=60 build-fuzz/corpus
// libFuzzer adds new inputs to the first corpus directory, so the corpus is a copy outside the
// source tree (never tests/bad_specs itself: the bad-spec test reads every file there).
// pointer-overflow is off: Eigen 3.4 forms row/block views of zero-size matrices (the B of a
// bare matrix, static gains with nx = 0) by adding an offset to their null data pointer, which
// UBSan reports on the first seed although nothing is dereferenced.
// Property: parse_spec_text() either returns a spec whose systems are well formed or throws
// InvalidArgument (NumericalFailure from a realization is also acceptable); anything else —
// another exception, a crash, a sanitizer report — is a bug.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    try {
        const dobshape::io::DesignSpec s = dobshape::io::parse_spec_text(text);
        if (s.plant.nu() < 1 || s.plant.ny() < 1 || s.W1.nu() != s.plant.nu() || s.W2.ny() != s.plant.ny()) __builtin_trap();
        if (!(s.gamma_factor >= 1.0)) __builtin_trap();
    } catch (const dobshape::InvalidArgument&) {
    } catch (const dobshape::NumericalFailure&) {
    }
    return 0;
}
