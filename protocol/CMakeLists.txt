# The wire: JSON control messages, binary mesh frames, the pose as JSON/OBJ.
add_library(pageturn_protocol
  frame.cpp
  messages.cpp
  pose_json.cpp
)
add_library(pageturn::protocol ALIAS pageturn_protocol)
target_include_directories(pageturn_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pageturn_protocol
  PUBLIC pageturn::models nlohmann_json::nlohmann_json
  PRIVATE pageturn::warnings)
