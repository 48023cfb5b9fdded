<?xml version='1.0' encoding='UTF-8'?>
<OpenSimDocument Version="30000">
	<InverseKinematicsTool>
		
		<results_directory> out </results_directory>
		
		<input_directory>  </input_directory>
		
		<model_file> ../../models/gait10dof18musc/subject01.osim </model_file>
		
		<constraint_weight>Inf</constraint_weight>
		
		<accuracy>1e-08</accuracy>
		
		<IKTaskSet>
			<objects>
<IKCoordinateTask name="knee_angle_r"><apply>true</apply><weight>20</weight><value_type>from_file</value_type></IKCoordinateTask>
<IKCoordinateTask name="hip_flexion_r"><apply>true</apply><weight>5</weight><value_type>from_file</value_type></IKCoordinateTask>

				<IKMarkerTask name="Sternum">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Acromium">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Acromium">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="Top.Head">
					
					<apply>true</apply>
					
					<weight>3</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.ASIS">
					
					<apply>true</apply>
					
					<weight>3</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.ASIS">
					
					<apply>true</apply>
					
					<weight>3</weight>
				</IKMarkerTask>
				<IKMarkerTask name="V.Sacral">
					
					<apply>true</apply>
					
					<weight>3</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Thigh.Upper">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Thigh.Front">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Thigh.Rear">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Knee.Lat">
					
					<apply>false</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Knee.Med">
					
					<apply>false</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Shank.Upper">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Shank.Front">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Shank.Rear">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Ankle.Lat">
					
					<apply>false</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Ankle.Med">
					
					<apply>false</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Heel">
					
					<apply>true</apply>
					
					<weight>2</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Midfoot.Sup">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Midfoot.Lat">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Toe.Lat">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Toe.Med">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="R.Toe.Tip">
					
					<apply>true</apply>
					
					<weight>2</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Thigh.Upper">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Thigh.Front">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Thigh.Rear">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Knee.Lat">
					
					<apply>false</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Knee.Med">
					
					<apply>false</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Shank.Upper">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Shank.Front">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Shank.Rear">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Ankle.Lat">
					
					<apply>false</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Ankle.Med">
					
					<apply>false</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Heel">
					
					<apply>true</apply>
					
					<weight>2</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Midfoot.Sup">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Midfoot.Lat">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Toe.Lat">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Toe.Med">
					
					<apply>true</apply>
					
					<weight>1</weight>
				</IKMarkerTask>
				<IKMarkerTask name="L.Toe.Tip">
					
					<apply>true</apply>
					
					<weight>2</weight>
				</IKMarkerTask>
			</objects>
			<groups />
		</IKTaskSet>
		
		<marker_file> ../../formats/subject01_walk.trc </marker_file>
		
		<coordinate_file> targets.mot </coordinate_file>
		
		<time_range> 0 2.5 </time_range>
		
		<report_errors> true </report_errors>
		
		<output_motion_file> opensim46_ik.mot </output_motion_file>
		
		<report_marker_locations> false </report_marker_locations>
	</InverseKinematicsTool>
</OpenSimDocument>