// libFuzzer target for the design-spec parser (issue 7).
//
// Build (clang from Debian; not part of the default CMake build):
//   clang++ -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -Isrc -I/usr/include/eigen3 \
//       fuzz/spec_fuzzer.cpp src/io/spec.cpp src/lti/*.cpp src/linalg/*.cpp -o build-fuzz/spec_fuzzer
//   build-fuzz/spec_fuzzer -max_total_time=60 tests/bad_specs paper_repro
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
