# A consumer project of the installed dobshape package, configured by
# tests/install/install_check.cmake with -DCMAKE_PREFIX_PATH=<scratch install prefix>.
cmake_minimum_required(VERSION 3.25)
project(dobshape_consumer LANGUAGES CXX)
find_package(dobshape 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
# Everything else (C++20, the include paths of dobshape, Eigen and nlohmann-json) comes with
# the imported target.
target_link_libraries(consumer PRIVATE dobshape::dobshape)
