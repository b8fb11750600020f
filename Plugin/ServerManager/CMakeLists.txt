# RAF::ServerManager: the client-side proxy classes of the plugin. They tie the filters'
# transfer functions to ParaView's colour maps (the Color Map Editor, presets) and show the
# recoloured image with its own colours; the VTK filters themselves know nothing of ParaView.
vtk_module_add_module(RAF::ServerManager
  CLASSES vtkSMRAFSourceProxy vtkSMRAFStoreReaderProxy)
