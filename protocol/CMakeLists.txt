# The wire: JSON control messages, binary mesh frames, the pose as JSON/OBJ.
pageturn_add_library(protocol
  SOURCES frame.cpp messages.cpp pose_json.cpp
  PUBLIC pageturn::models nlohmann_json::nlohmann_json)
