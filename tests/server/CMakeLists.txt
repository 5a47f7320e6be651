find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

bluedart_add_test(server_config_test SOURCES config_test.cpp LIBS bluedart::server)
bluedart_add_test(server_service_test SOURCES service_test.cpp
  LIBS bluedart::server bluedart::client PkgConfig::HTTPLIB)
bluedart_add_test(server_end_to_end_test SOURCES end_to_end_test.cpp
  LIBS bluedart::server bluedart::client)
