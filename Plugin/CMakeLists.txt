# The plugin: the VTK filters (RAF::Filters) and the proxy classes that tie them to ParaView's
# colour maps (RAF::ServerManager, Plugin/ServerManager).
paraview_add_plugin(RAF
  VERSION "${PROJECT_VERSION}"
  MODULES RAF::Filters RAF::ServerManager
  MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/../Filters/vtk.module"
               "${CMAKE_CURRENT_SOURCE_DIR}/ServerManager/vtk.module"
  SERVER_MANAGER_XML RayAttenuation.xml RAFRecolor.xml RAFStoreReader.xml)
