# RAF::Filters: thin VTK adapters over the core (Library/Core).
vtk_module_add_module(RAF::Filters
  CLASSES vtkRayAttenuationFunction vtkRAFImageMerge vtkRAFRecolor vtkRAFStoreReader
    vtkRAFStoreWriter)
vtk_module_link(RAF::Filters PRIVATE raf_core raf_parallel raf_io)
