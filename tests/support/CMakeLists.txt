microplast_add_gtest(test_support SOURCES test_csv.cpp test_plot.cpp LIBS microplast_support)
