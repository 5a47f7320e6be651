bluedart_add_test(mesh_test SOURCES mesh_test.cpp LIBS bluedart::core)
bluedart_add_test(shapes_test SOURCES shapes_test.cpp LIBS bluedart::core)
