# rdv_dds tests. Test names carry the prefix "dds." so `ctest -R dds` selects them.

# Type support, naming modes and settings: no network, label unit.
add_executable(test_dds_types
  naming_test.cpp
  type_support_test.cpp
  settings_test.cpp
)
target_link_libraries(test_dds_types PRIVATE rdv::dds GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_dds_types
  TEST_PREFIX "dds."
  PROPERTIES LABELS unit)

# Fast DDS 2.9 itself trips ASan's new-delete-type-mismatch check when a DataWriter is
# deleted (RTPSWriter::~RTPSWriter, inside libfastrtps): silence that one check only.
set(RDV_DDS_LOOPBACK_PROPERTIES LABELS integration TIMEOUT 60)
if(RDV_SANITIZE)
  list(APPEND RDV_DDS_LOOPBACK_PROPERTIES ENVIRONMENT "ASAN_OPTIONS=new_delete_type_mismatch=0")
endif()

# Real Fast DDS on UDP loopback (one unique domain per test process): label integration.
add_executable(test_dds_loopback
  loopback_test.cpp
)
target_link_libraries(test_dds_loopback PRIVATE rdv::dds GTest::gtest Threads::Threads rdv_test_support)
target_compile_definitions(test_dds_loopback PRIVATE
  RDV_LAUNCH_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/launch_scripts")
gtest_discover_tests(test_dds_loopback
  TEST_PREFIX "dds."
  DISCOVERY_TIMEOUT 30
  PROPERTIES ${RDV_DDS_LOOPBACK_PROPERTIES})

# EndpointTable peers (team identity by participant name) over real Fast DDS: label integration.
add_executable(test_dds_peers team_peers_test.cpp)
target_link_libraries(test_dds_peers PRIVATE rdv::dds_node GTest::gtest Threads::Threads rdv_test_support)
gtest_discover_tests(test_dds_peers
  TEST_PREFIX "dds."
  DISCOVERY_TIMEOUT 30
  PROPERTIES ${RDV_DDS_LOOPBACK_PROPERTIES})

# DDS-Security (builtin plugins) on UDP loopback, with credentials made by
# launch_scripts/make_credentials.sh during the test: label integration.
add_executable(test_dds_security
  security_test.cpp
)
target_link_libraries(test_dds_security PRIVATE rdv::dds GTest::gtest Threads::Threads rdv_test_support)
target_compile_definitions(test_dds_security PRIVATE
  RDV_LAUNCH_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/launch_scripts")
gtest_discover_tests(test_dds_security
  TEST_PREFIX "dds."
  DISCOVERY_TIMEOUT 30
  PROPERTIES ${RDV_DDS_LOOPBACK_PROPERTIES})

# The vehicles' checkpoint journal (node_support.hpp): files only, label unit.
add_executable(test_dds_checkpoint checkpoint_test.cpp)
target_link_libraries(test_dds_checkpoint PRIVATE rdv::dds_node GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_dds_checkpoint
  TEST_PREFIX "dds."
  PROPERTIES LABELS unit)

# The node lifecycle on a manual clock (every bound at its exact instant, no waiting) and the
# vehicle node base's announcement and resume rules: no network, label unit.
add_executable(test_dds_node lifecycle_test.cpp vehicle_node_test.cpp)
target_link_libraries(test_dds_node PRIVATE rdv::dds_node GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_dds_node
  TEST_PREFIX "dds."
  PROPERTIES LABELS unit)
