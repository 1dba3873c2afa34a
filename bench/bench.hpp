#pragma once
/// \file bench.hpp
/// \brief A minimal benchmark registry for `make bench`.
///
/// Each benchmark is a function that performs one unit of work. The runner calls it
/// repeatedly (at least `min_runs` times and for at least `min_seconds`), records the
/// wall time of each call and reports the median. Results go to build/bench.json as
/// {"<name>": {"median_s": <seconds>, "runs": <n>}, ...}.
///
/// Register with
/// \code
/// DOBSHAPE_BENCH(care_n10) { ... one unit of work ...; dobshape::bench::keep(result); }
/// \endcode
#include <functional>
#include <string>
#include <vector>

namespace dobshape::bench {

struct Entry {
    std::string name;
    std::function<void()> body;
};

std::vector<Entry>& registry();

struct Registrar {
    Registrar(const char* name, std::function<void()> body) { registry().push_back({name, std::move(body)}); }
};

/// Prevent the optimizer from discarding a computed value.
template <class T>
inline void keep(const T& value) {
    asm volatile("" : : "g"(&value) : "memory");
}

}  // namespace dobshape::bench

#define DOBSHAPE_BENCH(name)                                                        \
    static void dobshape_bench_##name();                                            \
    static ::dobshape::bench::Registrar dobshape_bench_reg_##name(#name, &dobshape_bench_##name); \
    static void dobshape_bench_##name()
