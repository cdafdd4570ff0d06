# Robustness at the schema's defaults (pipeline/config/schema/analysis.py, RobustnessConf).
{}
