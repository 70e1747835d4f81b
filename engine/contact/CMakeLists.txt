add_library(pyrobed_contact
  contact_history.cpp
  contact_forces.cpp)
add_library(pyrobed::contact ALIAS pyrobed_contact)
target_link_libraries(pyrobed_contact PUBLIC pyrobed::particles PRIVATE pyrobed_warnings)
