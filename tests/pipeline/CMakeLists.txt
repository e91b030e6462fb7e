# Concurrency tests carry the label "concurrency": .ci/run runs them again under TSan.
vtp_add_test(NAME ring_buffer_test SOURCES ring_buffer_test.cpp LIBS vtp::pipeline
             LABELS concurrency)
