crackle_library(crackle_io)
target_link_libraries(crackle_io PUBLIC crackle_model nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
