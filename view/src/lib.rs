//! The outside view of a run (`rollout-view`, issue 35): FlightGear's native FDM protocol, the
//! `FGNetFDM` packet of `net_fdm.hxx` (version 24) that JSBSim's `<output type="FLIGHTGEAR">`
//! sends and FlightGear reads with `--fdm=null --native-fdm=socket,in,RATE,,PORT,udp`
//! ([`fgnetfdm`]).

#![deny(missing_docs)]

pub mod fgnetfdm;
