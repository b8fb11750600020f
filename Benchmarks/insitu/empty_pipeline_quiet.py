# script-version: 2
"""empty_pipeline.py with the one change raf_pipeline.py makes at import: on processes whose VTK
log prints nothing (ParaView's satellites), ParaView's Python logger drops its records instead
of formatting and emitting each (raf_catalyst_support.quiet_silent_logging)."""
import logging

import paraview
from paraview import catalyst
from paraview.simple import PVTrivialProducer
from vtkmodules.vtkCommonCore import vtkLogger

if vtkLogger.GetCurrentVerbosityCutoff() == vtkLogger.VERBOSITY_OFF:
    paraview.logger.setLevel(logging.CRITICAL + 1)

options = catalyst.Options()
producer = PVTrivialProducer(registrationName="input")


def catalyst_execute(info):
    pass
