// Catch2 2.13 main for the dobshape test suite.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
