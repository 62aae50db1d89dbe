# A consumer of the installed library through find_package(texspace):
# the C test and example (C99) and the C++17 test and example, against the
# shared target texspace::texspace, and the C test once more against
# texspace::texspace_static. Configured by tests.d/c.sh with
# CMAKE_PREFIX_PATH set to the scratch prefix.
cmake_minimum_required(VERSION 3.16)
project(texspace_consumer C CXX)

find_package(texspace 0.1 REQUIRED)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
add_compile_options(-Wall -Wextra -Werror -pedantic)

set(here ${CMAKE_CURRENT_SOURCE_DIR})
set(repo ${here}/../../../..)
find_package(Threads REQUIRED)

add_executable(test_c ${here}/../c/test_texspace.c)
target_link_libraries(test_c PRIVATE texspace::texspace Threads::Threads m)
add_executable(test_c_static ${here}/../c/test_texspace.c)
target_link_libraries(test_c_static PRIVATE texspace::texspace_static Threads::Threads m)
add_executable(test_cpp ${here}/../cpp/test_texspace.cpp)
target_link_libraries(test_cpp PRIVATE texspace::texspace)
add_executable(frames ${repo}/examples/c/frames.c)
target_link_libraries(frames PRIVATE texspace::texspace)
add_executable(interleaved ${repo}/examples/cpp/interleaved.cpp)
target_link_libraries(interleaved PRIVATE texspace::texspace)
