# script-version: 2
"""A Catalyst pipeline that does nothing: a producer on the channel "input" and an empty
catalyst_execute. With catalyst_call_cost it measures what one CoProcess costs by itself."""
from paraview import catalyst
from paraview.simple import PVTrivialProducer

options = catalyst.Options()
producer = PVTrivialProducer(registrationName="input")


def catalyst_execute(info):
    pass
