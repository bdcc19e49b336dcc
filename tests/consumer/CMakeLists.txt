# A tiny program built against an installed selfcal with find_package.
cmake_minimum_required(VERSION 3.18)
project(selfcal_consumer C)
find_package(selfcal REQUIRED)
add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE selfcal::selfcal)
