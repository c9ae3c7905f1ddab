"""Register the team's own vessel under the name the tests use: that is all pytest-wpgen needs."""

from nomoto import NomotoShip

from pytest_wpgen import vessels

vessels.register("nomoto", NomotoShip)       # the factory: any callable returning the vessel
