# sss-embree-render: the renderer of `sss render` as a C++ host of the C ABI, over Embree 3.
#
#   cmake -S kernel/capi/examples/embree-host -B out/embree-host -DCMAKE_BUILD_TYPE=Release
#   cmake --build out/embree-host
#
# builds out/embree-host/sss-embree-render. The C ABI's staticlib is built by cargo as part
# of the build (`cargo build --release -p sss-capi`, in SSS_CARGO_TARGET_DIR, by default the
# workspace's target/). Needs Debian's libembree-dev, libtomlplusplus-dev and
# libtinyobjloader-dev.
cmake_minimum_required(VERSION 3.16)
project(sss_embree_host LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
endif()

get_filename_component(SSS_REPOSITORY "${CMAKE_CURRENT_SOURCE_DIR}/../../../.." ABSOLUTE)
set(SSS_CARGO_TARGET_DIR "${SSS_REPOSITORY}/target" CACHE PATH "cargo's target directory")
find_program(CARGO cargo REQUIRED)

find_package(embree 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(Threads REQUIRED)

set(SSS_CAPI_LIB "${SSS_CARGO_TARGET_DIR}/release/libsss_capi.a")
# cargo decides what is out of date; the target always asks it.
add_custom_target(sss_capi_staticlib
    COMMAND ${CMAKE_COMMAND} -E env CARGO_TARGET_DIR=${SSS_CARGO_TARGET_DIR}
            ${CARGO} build --release -p sss-capi
    WORKING_DIRECTORY "${SSS_REPOSITORY}"
    BYPRODUCTS "${SSS_CAPI_LIB}"
    COMMENT "cargo build --release -p sss-capi"
    VERBATIM)
add_library(sss_capi STATIC IMPORTED)
set_target_properties(sss_capi PROPERTIES
    IMPORTED_LOCATION "${SSS_CAPI_LIB}"
    INTERFACE_INCLUDE_DIRECTORIES "${SSS_REPOSITORY}/kernel/capi/include")
add_dependencies(sss_capi sss_capi_staticlib)

add_executable(sss-embree-render main.cpp)
target_compile_definitions(sss-embree-render PRIVATE SSS_REPOSITORY="${SSS_REPOSITORY}")
target_compile_options(sss-embree-render PRIVATE -Wall -Wextra)
target_link_libraries(sss-embree-render PRIVATE
    sss_capi embree tinyobjloader Threads::Threads ${CMAKE_DL_LIBS} m)
