# Proves that an installed dhik is usable with find_package.
cmake_minimum_required(VERSION 3.25)
project(dhik_consumer LANGUAGES CXX)
find_package(dhik REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE dhik::dhik)
