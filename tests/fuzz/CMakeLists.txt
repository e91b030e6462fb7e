# libFuzzer target for the .vtlog reader (clang only; `make fuzz` builds and runs it).
set(vtlog_fuzz_sources ${PROJECT_SOURCE_DIR}/pipeline/record/crc32c.cpp
                       ${PROJECT_SOURCE_DIR}/pipeline/record/log_reader.cpp)
add_executable(vtlog_reader_fuzz vtlog_reader_fuzz.cpp ${vtlog_fuzz_sources})
target_include_directories(vtlog_reader_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(vtlog_reader_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -g -O1
                                                 -Wall -Wextra -Werror)
target_link_options(vtlog_reader_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
add_executable(vtlog_fuzz_seeds vtlog_fuzz_seeds.cpp
               ${PROJECT_SOURCE_DIR}/pipeline/record/crc32c.cpp
               ${PROJECT_SOURCE_DIR}/pipeline/record/log_writer.cpp)
target_include_directories(vtlog_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR})
