bluedart_add_test(proto_options_test SOURCES options_test.cpp LIBS bluedart::proto)
bluedart_add_test(proto_job_test SOURCES job_test.cpp LIBS bluedart::proto)
bluedart_add_test(proto_spectrum_test SOURCES spectrum_test.cpp LIBS bluedart::proto)
bluedart_add_test(proto_utf8_test SOURCES utf8_test.cpp LIBS bluedart::proto)
