add_executable(navmc main.cpp)
target_link_libraries(navmc PRIVATE navmc::core CLI11::CLI11 fmt::fmt navmc_options)
