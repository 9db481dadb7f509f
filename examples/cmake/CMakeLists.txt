# Generate the PUMA 560's dynamics with dyngen at build time and build a controller step.
#   cmake -S . -B build && cmake --build build && ./build/controller
# DYNGEN is the dyngen program, found on PATH unless given; it may be a command with
# arguments as a CMake list: -DDYNGEN="/usr/bin/python3;-m;dyngen".
cmake_minimum_required(VERSION 3.20)  # DEPFILE for the Makefile generators
project(dyngen_example C)

if(NOT DEFINED DYNGEN)  # given, it is used as it is (find_program would make a list's
  find_program(DYNGEN dyngen REQUIRED)  # arguments into absolute paths)
endif()
set(ROBOT "${CMAKE_CURRENT_SOURCE_DIR}/../../robots/puma560.yaml" CACHE FILEPATH "robot description")
set(GENERATED
    "${CMAKE_CURRENT_BINARY_DIR}/puma560_dynamics.c"
    "${CMAKE_CURRENT_BINARY_DIR}/puma560_dynamics.h")

add_custom_command(
    OUTPUT ${GENERATED}
    COMMAND ${DYNGEN} generate "${ROBOT}" --target c -o "${CMAKE_CURRENT_BINARY_DIR}"
            --depfile "${CMAKE_CURRENT_BINARY_DIR}/puma560.d" --quiet
    DEPENDS "${ROBOT}"
    DEPFILE "${CMAKE_CURRENT_BINARY_DIR}/puma560.d"
    COMMENT "dyngen: generating the PUMA 560 dynamics"
    VERBATIM)

add_executable(controller ../controller.c ${GENERATED})
set_target_properties(controller PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(controller PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_include_directories(controller PRIVATE "${CMAKE_CURRENT_BINARY_DIR}")
target_link_libraries(controller PRIVATE m)
