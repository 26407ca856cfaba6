# Builds the examples against an installed cook_torrance:
#
#   cmake -S c_examples -B build -DCMAKE_PREFIX_PATH=/usr/local [-DCOOK_TORRANCE_STATIC=ON]
#   cmake --build build
cmake_minimum_required(VERSION 3.13)
project(cook_torrance_examples C)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
add_compile_options(-Wall -Wextra -Wpedantic -Werror)

option(COOK_TORRANCE_STATIC "Link the static cook_torrance library" OFF)
find_package(cook_torrance 0.2 REQUIRED)
if(COOK_TORRANCE_STATIC)
    set(cook_torrance_target cook_torrance::cook_torrance_static)
else()
    set(cook_torrance_target cook_torrance::cook_torrance)
endif()

add_executable(basic basic.c)
target_link_libraries(basic PRIVATE ${cook_torrance_target} m)

find_package(Threads REQUIRED)
find_package(embree 4 QUIET)
if(embree_FOUND)
    set(embree_definitions COOK_TORRANCE_EMBREE4)
else()
    find_package(embree 3.0 QUIET)
endif()
if(embree_FOUND)
    file(GLOB demo_sources CONFIGURE_DEPENDS demo/*.c common/*.c)
    add_executable(embree_demo ${demo_sources})
    target_include_directories(embree_demo PRIVATE common)
    target_compile_definitions(embree_demo PRIVATE ${embree_definitions})
    target_link_libraries(embree_demo PRIVATE ${cook_torrance_target} embree Threads::Threads m)
else()
    message(WARNING "Embree 3 or 4 not found: embree_demo is not built")
endif()
