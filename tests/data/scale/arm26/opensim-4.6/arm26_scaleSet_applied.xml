<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40600">
	<ScaleSet name="ScaleSet">
		<objects>
			<Scale>
				<scales> 1 1 1</scales>
				<segment>ground</segment>
				<apply>true</apply>
			</Scale>
			<Scale>
				<scales> 0.9 1.1 1</scales>
				<segment>base</segment>
				<apply>true</apply>
			</Scale>
			<Scale>
				<scales> 1.05 1.15 0.95</scales>
				<segment>r_humerus</segment>
				<apply>true</apply>
			</Scale>
			<Scale>
				<scales> 1 1.00222 1</scales>
				<segment>r_ulna_radius_hand</segment>
				<apply>true</apply>
			</Scale>
			<Scale>
				<scales> 1 1 1</scales>
				<segment>ground_offset</segment>
				<apply>true</apply>
			</Scale>
			<Scale>
				<scales> 1 1 1</scales>
				<segment>base_offset</segment>
				<apply>true</apply>
			</Scale>
			<Scale>
				<scales> 1 1 1</scales>
				<segment>base_offset</segment>
				<apply>true</apply>
			</Scale>
			<Scale>
				<scales> 1 1 1</scales>
				<segment>r_humerus_offset</segment>
				<apply>true</apply>
			</Scale>
			<Scale>
				<scales> 1 1 1</scales>
				<segment>r_humerus_offset</segment>
				<apply>true</apply>
			</Scale>
			<Scale>
				<scales> 1 1 1</scales>
				<segment>r_ulna_radius_hand_offset</segment>
				<apply>true</apply>
			</Scale>
		</objects>
		<groups />
	</ScaleSet>
</OpenSimDocument>
