"""``rollout-jsbsim``: a JSBSim aircraft as a rollout aircraft file: import, and a survey of every aircraft JSBSim ships.

    rollout-jsbsim import NAME_OR_XML --out configs/aircraft/NAME.toml [--speed-kt 40]
    rollout-jsbsim survey --out DIR [--validate] [NAME ...] (rollout.jsbsim.survey)
    rollout-jsbsim validate NAME --maneuver M --speed-kt U --size X --out DIR (rollout.jsbsim.validate)

NAME_OR_XML is one of JSBSim's shipped aircraft (``jsbsim.get_default_root_dir()/aircraft/
NAME/NAME.xml``) or the path of an aircraft XML in JSBSim's layout (``ROOT/aircraft/NAME/
NAME.xml``, with ROOT holding ``engine/`` and ``systems/``). The output is a
``tire_model = "jsbsim"`` aircraft file (its keys: README, "Configuration files"): mass, c.g. and inertia
as JSBSim computes them after loading the model and running the initial condition; every
contact unit of ``<ground_reactions>`` (parsed here with :mod:`xml.etree`, units converted as
JSBSim's FGXMLElement converts them); the aerodynamic derivatives of the plant's model
(``plant/src/aero.rs``) taken from JSBSim's own aerodynamics on its gear at ``--speed-kt`` by
central differences; control limits from JSBSim's FCS. Every value carries a comment naming
the XML element or JSBSim property it came from, and what cannot be mapped is listed in the
header. Anything the importer does not understand is refused with exit status 2 and a
message naming it; the file is written only when complete.

The package, one job a module: :mod:`.common` (the refusal, shared constants), :mod:`.xml`
(the aircraft XML), :mod:`.fdm` (JSBSim itself), :mod:`.gear` and :mod:`.aero` (the [[gear]],
[aero] and [controls] tables), :mod:`.render` (the TOML text), :mod:`.importer` (one import),
:mod:`.survey`, :mod:`.validate`, and :mod:`.cli`, the console script, the only module that
imports the survey and the validation (which import the importer). Importing the package loads
the importer, not the CLI.

The importer does not use the Rust extension; importing it loads the ``rollout`` package (whose
``__init__`` loads the extension) but nothing here calls it (the survey and the validation do).
"""

from __future__ import annotations

from .common import KT_TO_FPS, MAX_GEAR, ImportRefused, refuse
from .fdm import Fdm, Rest, State, resolve, settle_on_gear
from .importer import import_aircraft
from .xml import Contact, Law, beta_table_extent, convert, parse_contacts, unmapped_elements

__all__ = ["KT_TO_FPS", "MAX_GEAR", "ImportRefused", "refuse", "Fdm", "Rest", "State", "resolve",
           "settle_on_gear", "import_aircraft", "Contact", "Law", "beta_table_extent", "convert",
           "parse_contacts", "unmapped_elements"]
