# An out-of-tree project that uses the installed package, as a ros2_control controller package would:
# a shared "plugin" and an executable on trajscale::trajscale (static), an executable on
# trajscale::shared, and a C program. Run by tests/Makefile (`make cmake-consumer`) against a
# package installed into a temporary prefix (-DCMAKE_PREFIX_PATH=...).
cmake_minimum_required(VERSION 3.16)
project(trajscale_consumer LANGUAGES C CXX)

find_package(trajscale 0.1 CONFIG REQUIRED)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
add_compile_options(-Wall -Wextra -Werror)

add_library(plugin SHARED plugin.cpp)
target_link_libraries(plugin PRIVATE trajscale::trajscale)

add_executable(consumer_plugin main.cpp)
target_compile_definitions(consumer_plugin PRIVATE USE_PLUGIN)
target_link_libraries(consumer_plugin PRIVATE plugin)

add_executable(consumer_shared main.cpp plugin.cpp)
target_link_libraries(consumer_shared PRIVATE trajscale::shared)

add_executable(consumer_c main.c)
target_link_libraries(consumer_c PRIVATE trajscale::trajscale)
