# The include-direction check of docs/code_layout.md over the source tree: layout.<Suite>.<Test>.
rdv_add_unit_test(test_layout PREFIX "layout." SOURCES layout_test.cpp)
target_compile_definitions(test_layout PRIVATE RDV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
