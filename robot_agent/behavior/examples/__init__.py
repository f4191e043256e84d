"""Examples built on the behaviour framework (`robot_agent.behavior.framework`)."""
