# A project of someone else's: it embeds stance's contact solver through the
# installed package (tests/package/install_and_consume.sh builds it).
cmake_minimum_required(VERSION 3.22)
project(stance_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(stance 0.1 REQUIRED COMPONENTS contact)

add_executable(solve_contact solve_contact.cpp)
target_link_libraries(solve_contact PRIVATE stance::contact stance::contact_json)
