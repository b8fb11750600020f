# RAF::Filters: thin VTK adapters over the core (Library/Core).
vtk_module_add_module(RAF::Filters
  CLASSES vtkRayAttenuationFunction vtkRAFImageMerge vtkRAFRecolor vtkRAFStoreReader
    vtkRAFStoreWriter
  SOURCES vtkRAFOutputFields.cxx
  PRIVATE_HEADERS vtkRAFOutputFields.h vtkRAFOutputPresentation.h)
vtk_module_link(RAF::Filters PRIVATE raf_core raf_parallel raf_io)
