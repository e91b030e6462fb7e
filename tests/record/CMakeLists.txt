vtp_add_test(NAME log_format_test SOURCES log_format_test.cpp LIBS vtp::record vtp::schemas)
vtp_add_test(NAME record_stages_test SOURCES record_stages_test.cpp LIBS vtp::stages
             LABELS concurrency)
