"""The simulation loop: scenarios, the tick scheduler, logs and run outputs."""
