//! Stage 1: planetary-gearbox brute force and the gear-ratio → actuator table (work in progress).
